add_subdirectory(navigation)

# The tuner's journal reader, shared by strnav, its test and its fuzz target.
add_library(strnav_tune_journal STATIC tune_journal.cc)
target_include_directories(strnav_tune_journal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(strnav_tune_journal PUBLIC strnav::tuning strnav::common CLI11::CLI11
                      nlohmann_json::nlohmann_json fmt::fmt)
strnav_warnings(strnav_tune_journal)

# The commands of the strnav CLI, as a static library: the strnav executable and
# strnav_sim_node (which runs `strnav demo`'s mission over ROS) link it.
add_library(strnav_commands STATIC bench_all.cc bench_qp.cc bench_estimation.cc plan_commands.cc
            track_commands.cc tune_commands.cc sim_commands.cc demo_commands.cc mission_runner.cc
            mission_faults.cc eval_commands.cc plot.cc output.cc floor_commands.cc bench_icp3d.cc
            bench_icp3d_pcl.cc cloud_commands.cc config_commands.cc register_command.cc
            localize_command.cc)
target_include_directories(strnav_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(strnav_commands PUBLIC strnav::common strnav::optimization strnav::model
                      strnav::control strnav::sim strnav::tuning strnav::planning
                      strnav::estimation strnav::datasets strnav::navigation strnav_tune_journal CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt
                      # only bench_icp3d_pcl.cc includes PCL (ICP and GICP for B5 icp3d)
                      PRIVATE pcl_registration)
strnav_warnings(strnav_commands)
# The commands are glue (options, files, reports) around the libraries, which do the
# work at -O3: at -O1 in Release they compile in about a third less time (make test's
# 15 minutes on 2 cores; the results are the same without -ffast-math). The two files
# whose own loops run long stay at -O3: PCL's registration templates, timed by B5
# icp3d, and the mission loop.
target_compile_options(strnav_commands PRIVATE $<$<CONFIG:Release>:-O1>)
set_source_files_properties(bench_icp3d_pcl.cc mission_runner.cc
                            PROPERTIES COMPILE_OPTIONS $<$<CONFIG:Release>:-O3>)
add_executable(strnav main.cc)
target_link_libraries(strnav PRIVATE strnav_commands)
target_compile_options(strnav PRIVATE $<$<CONFIG:Release>:-O1>)
strnav_warnings(strnav)
install(TARGETS strnav RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The ROS 1 nodes (roscpp, tf2_ros): strnav_node and strnav_sim_node.
if(STRNAV_BUILD_ROS)
  add_subdirectory(ros)
endif()
