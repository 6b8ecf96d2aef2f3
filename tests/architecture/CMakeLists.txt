# The libraries' layering (what each may link; ROS and PCL only where they belong),
# checked on this build tree's link interfaces and on what ldd loads.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME library_layering
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py
                 ${CMAKE_BINARY_DIR})
