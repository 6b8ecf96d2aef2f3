add_executable(strnav main.cc bench_qp.cc output.cc)
target_link_libraries(strnav PRIVATE strnav::optimization strnav::vehicle strnav::planning
                      strnav::estimation CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
strnav_warnings(strnav)
install(TARGETS strnav RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
