cmake_minimum_required(VERSION 3.20)
project(strnav_consumer LANGUAGES C CXX)
find_package(strnav 0.1 REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE strnav::optimization)
# The navigator embedded (its dependencies come with the strnav::navigation target).
add_executable(navigate navigate.cc)
target_link_libraries(navigate PRIVATE strnav::navigation)
