find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(winnow_tests
  test_contact_law.cpp
  test_impacts.cpp
  test_rolling.cpp
  test_conservation.cpp)
target_link_libraries(winnow_tests PRIVATE winnow_io GTest::gtest_main)
winnow_target_defaults(winnow_tests)
gtest_discover_tests(winnow_tests DISCOVERY_TIMEOUT 60)
