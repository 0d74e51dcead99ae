# Verification tests of the built-in CFD solver (docs/cfd.md "Verification").
add_executable(winnow_cfd_tests
  test_cfd_input.cpp
  test_cfd_outlet.cpp
  test_cfd_poiseuille.cpp
  test_cfd_cavity.cpp
  test_cfd_packed_bed.cpp
  test_cfd_mass.cpp
  test_cfd_threads.cpp
  test_cfd_channel.cpp
  test_cfd_distributor.cpp
  test_cfd_case.cpp
  test_cfd_time_order.cpp
  test_cfd_stress.cpp
  test_cfd_restart.cpp
  test_cfd_inlet_schedule.cpp
  test_owned_ranges.cpp)
target_link_libraries(winnow_cfd_tests PRIVATE winnow_formats GTest::gtest_main OpenMP::OpenMP_CXX)
winnow_target_defaults(winnow_cfd_tests)
# Passive waiting under ctest -j: tests/CMakeLists.txt says why.
gtest_discover_tests(winnow_cfd_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${WINNOW_TEST_ENVIRONMENT}")
