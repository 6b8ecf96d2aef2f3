# STRNAV_SANITIZE=ON builds every target (libraries, tests, the CLI) with
# AddressSanitizer and UndefinedBehaviorSanitizer; undefined behaviour aborts
# (-fno-sanitize-recover), so a test that hits it fails. Third-party libraries come
# from Debian and stay uninstrumented, which ASan allows.
# STRNAV_FUZZ=ON (clang only) also instruments everything for libFuzzer's coverage
# and builds the fuzz targets of tests/fuzz; it implies STRNAV_SANITIZE.
option(STRNAV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(STRNAV_FUZZ "Build the libFuzzer targets of tests/fuzz (clang, implies STRNAV_SANITIZE)" OFF)

if(STRNAV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "STRNAV_FUZZ needs clang (libFuzzer): configure with CXX=clang++-14")
  endif()
  set(STRNAV_SANITIZE ON CACHE BOOL "" FORCE)
endif()

if(STRNAV_SANITIZE)
  set(STRNAV_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined
                            -fno-omit-frame-pointer)
  if(STRNAV_FUZZ)
    list(APPEND STRNAV_SANITIZE_FLAGS -fsanitize=fuzzer-no-link)
  endif()
  # Line tables are enough for symbolized stack traces and keep the links small.
  add_compile_options(${STRNAV_SANITIZE_FLAGS} -gline-tables-only)
  add_link_options(-fsanitize=address,undefined)
endif()
