# strnav::common — what every module shares and nothing heavy: the message set
# (messages.h), the strict YAML reader,
# atomic result files, the text of data files (plain or bzip2), statistics, the one
# parallel loop. yaml-cpp and libbz2 stay private (yaml_reader.h needs yaml-cpp in a
# project that includes it).
find_package(yaml-cpp REQUIRED)
strnav_add_module(common
  SOURCES src/atomic_file.cc src/params.cc src/text_lines.cc src/yaml_reader.cc
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp BZip2::BZip2)
