include(GoogleTest)

# strnav_add_test(NAME SOURCES ... LIBS ...): one GoogleTest binary, its tests
# registered with ctest one by one, with STRNAV_DATA_DIR set to the data folder.
set(STRNAV_TEST_DATA_DIR "${CMAKE_SOURCE_DIR}/data" CACHE PATH "The data folder the tests read")
set(STRNAV_DATA_DIR "${STRNAV_TEST_DATA_DIR}")
function(strnav_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  strnav_warnings(${name})
  # The test's own code at -O1 in Release: the code under test is the libraries' (built
  # at -O3); the suites' template-heavy sources compile in a third to a half less time at
  # -O1 (without -ffast-math the floating-point results are the same), and a third of
  # the build is test code (make test's 15 minutes on 2 cores).
  target_compile_options(${name} PRIVATE $<$<CONFIG:Release>:-O1>)
  # The repo's own files (configs, the demo map) are found through STRNAV_SOURCE_DIR.
  target_compile_definitions(${name} PRIVATE STRNAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(${name}
    PROPERTIES ENVIRONMENT "STRNAV_DATA_DIR=${STRNAV_DATA_DIR}"
               SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]"
    DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(common)
add_subdirectory(optimization)
add_subdirectory(vehicle)
add_subdirectory(planning)
add_subdirectory(estimation)
add_subdirectory(navigation)
add_subdirectory(apps)
add_subdirectory(install)
add_subdirectory(architecture)
add_subdirectory(data)
if(STRNAV_BUILD_ROS)
  add_subdirectory(ros)
endif()
if(STRNAV_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The code is formatted with the root .clang-format (run `make format` to fix).
find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
  add_test(NAME clang_format_check
           COMMAND bash -c "find common optimization vehicle planning estimation apps tests \\( -name '*.h' -o -name '*.cc' \\) -print0 | xargs -0 ${CLANG_FORMAT} --dry-run --Werror"
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
endif()

# libFuzzer targets, one per reader (STRNAV_FUZZ=ON; see docs/testing.md).
if(STRNAV_FUZZ)
  add_subdirectory(fuzz)
endif()
