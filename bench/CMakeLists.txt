add_executable(dem_bed dem_bed.cpp)
target_link_libraries(dem_bed PRIVATE winnow_io)
winnow_target_defaults(dem_bed)
