# Finds the third-party packages strnav builds against (Debian 12 versions; see
# scripts/install-deps.sh). Heavy packages are found only by the modules that use them.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(NLopt 2.7 REQUIRED)
find_package(PkgConfig REQUIRED)
# Ipopt 3.11 ships only a pkg-config file.
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
if(STRNAV_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(STRNAV_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
