# strnav_add_module(NAME SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ...)
# Declares one module library `strnav_<NAME>` with alias `strnav::<NAME>`, its public
# headers under <NAME>/include, warnings on, and its install rules.
function(strnav_add_module name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  set(target strnav_${name})
  add_library(${target} ${ARG_SOURCES})
  add_library(strnav::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME strnav_${name})
  target_include_directories(${target} PUBLIC
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  strnav_warnings(${target})
  install(TARGETS ${target} EXPORT strnavTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  # Headers that bring yaml-cpp or ROS (linked privately) serve strnav's own .cc files only.
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          PATTERN "yaml_reader.h" EXCLUDE PATTERN "params_yaml.h" EXCLUDE
          PATTERN "*ros_messages.h" EXCLUDE)
  set_property(GLOBAL APPEND PROPERTY STRNAV_MODULES ${name})
endfunction()

# Writes <build>/link_interfaces.txt, one line per module: `name: deps` (what it links,
# public and private, generator expressions evaluated). tests/architecture checks it
# against the layering rules, and docs/architecture.md's module graph is drawn from it.
function(strnav_write_link_interfaces)
  get_property(modules GLOBAL PROPERTY STRNAV_MODULES)
  set(content "")
  foreach(m ${modules})
    string(APPEND content "${m}: $<JOIN:$<TARGET_PROPERTY:strnav_${m},LINK_LIBRARIES>, >\n")
  endforeach()
  file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/link_interfaces.txt CONTENT "${content}")
endfunction()

function(strnav_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(STRNAV_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
