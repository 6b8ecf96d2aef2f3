# libFuzzer targets, one executable per reader: fuzz_NAME is fuzz_readers.cc (compiled
# once) and a generated line naming its target NAME (STRNAV_FUZZ=ON; docs/testing.md
# says how to run them).
# scripts/fuzz-corpus.py makes their seed corpora from the repository's data.

set(STRNAV_FUZZ_TARGETS
    ros_map
    bag
    movingai_map
    movingai_scen
    carmen
    carmen_bz2
    relations
    pcd
    vtk
    ply
    cloud_csv
    kitti_bin
    tum
    euroc
    kitti
    kitti_times
    mat
    reference_csv
    scenario_yaml
    vehicle_yaml
    controller_yaml
    profile_yaml
    ekf_yaml
    lio_yaml
    tune_space_yaml
    navigator_yaml
    tune_journal
)
add_library(strnav_fuzz_readers OBJECT fuzz_readers.cc)
target_compile_options(strnav_fuzz_readers PRIVATE -fsanitize=fuzzer)
target_link_libraries(strnav_fuzz_readers PUBLIC strnav::planning strnav::datasets strnav::sim
                      strnav::control strnav::navigation strnav_tune_journal)
target_compile_definitions(strnav_fuzz_readers PRIVATE STRNAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
strnav_warnings(strnav_fuzz_readers)
foreach(name ${STRNAV_FUZZ_TARGETS})
  set(named ${CMAKE_CURRENT_BINARY_DIR}/target_${name}.cc)
  file(WRITE ${named} "extern const char kStrnavFuzzTarget[];\nconst char kStrnavFuzzTarget[] = \"${name}\";\n")
  add_executable(fuzz_${name} ${named})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE strnav_fuzz_readers)
  list(APPEND fuzzers fuzz_${name})
endforeach()
add_custom_target(fuzzers DEPENDS ${fuzzers})
# The list scripts/fuzz-run.sh reads: one target a line.
list(JOIN STRNAV_FUZZ_TARGETS "\n" fuzzer_lines)
file(WRITE ${CMAKE_BINARY_DIR}/fuzz/targets.txt "${fuzzer_lines}\n")
