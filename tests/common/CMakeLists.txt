# The strict YAML reader (yaml-cpp is private to the modules; the test links it),
# statistics, the parallel loop, atomic files and the text of files (libbz2 makes the
# compressed ones).
strnav_add_test(common_test
  SOURCES yaml_reader_test.cc stats_test.cc parallel_for_test.cc params_test.cc
          atomic_file_test.cc text_lines_test.cc
  LIBS strnav::common yaml-cpp BZip2::BZip2)
