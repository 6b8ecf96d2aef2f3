strnav_add_test(optimization_lie_test
  SOURCES lie_test.cc lie_manifolds_test.cc
  LIBS strnav::optimization Ceres::ceres GTest::gmock)
strnav_add_test(optimization_qp_test
  SOURCES qp_test.cc qp_validation_test.cc ltv_mpc_test.cc
  LIBS strnav::optimization)
strnav_add_test(optimization_nlp_test
  SOURCES nlp_test.cc registry_test.cc
  LIBS strnav::optimization)
