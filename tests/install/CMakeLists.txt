# Installs strnav into a scratch prefix, moves it, runs the installed strnav outside the
# source tree and builds a tiny outside project against it with find_package(strnav).
add_test(NAME install_and_consume
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${CMAKE_CURRENT_BINARY_DIR}/scratch
                 ${CMAKE_SOURCE_DIR})
set_tests_properties(install_and_consume PROPERTIES TIMEOUT 600 COST 10)
# cpack -G DEB: the package declares its run-time dependencies and its strnav runs.
find_program(DPKG_DEB dpkg-deb)
if(DPKG_DEB)
  add_test(NAME debian_package
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deb_test.sh ${CMAKE_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/deb_scratch)
  set_tests_properties(debian_package PROPERTIES TIMEOUT 600 COST 45)
endif()
