add_executable(winnow winnow.cpp)
target_link_libraries(winnow PRIVATE winnow_server winnow_drivers)
winnow_target_defaults(winnow)
