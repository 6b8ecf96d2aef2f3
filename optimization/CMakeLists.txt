# strnav::optimization — Lie groups and their Ceres manifolds, the problem interface
# (QpProblem, NlpProblem), the solver backends (active set, Ipopt, NLopt) and their
# registry, LTV-MPC condensing. Ipopt and NLopt stay private.
strnav_add_module(optimization
  SOURCES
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
  PUBLIC_DEPS Eigen3::Eigen Ceres::ceres
  PRIVATE_DEPS PkgConfig::IPOPT NLopt::nlopt fmt::fmt)
