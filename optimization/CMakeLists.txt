# strnav::optimization — Lie groups, the problem interface, solver backends, the
# strict YAML reader the other modules share (yaml-cpp stays private to them).
find_package(yaml-cpp REQUIRED)
strnav_add_module(optimization
  SOURCES
    src/atomic_file.cc
    src/lie.cc
    src/lie_manifolds.cc
    src/qp_problem.cc
    src/nlp_problem.cc
    src/active_set_qp.cc
    src/ipopt_backend.cc
    src/nlopt_backend.cc
    src/solver_registry.cc
    src/fault_injection_qp.cc
    src/random_qp.cc
    src/ltv_mpc.cc
    src/yaml_reader.cc
  PUBLIC_DEPS Eigen3::Eigen Ceres::ceres
  PRIVATE_DEPS PkgConfig::IPOPT NLopt::nlopt fmt::fmt yaml-cpp)
