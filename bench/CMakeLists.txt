add_executable(dem_bed dem_bed.cpp)
target_link_libraries(dem_bed PRIVATE winnow_formats)
winnow_target_defaults(dem_bed)

add_executable(dem_polydisperse dem_polydisperse.cpp)
target_link_libraries(dem_polydisperse PRIVATE winnow_formats)
winnow_target_defaults(dem_polydisperse)

add_executable(coupling coupling.cpp)
target_link_libraries(coupling PRIVATE winnow_formats)
winnow_target_defaults(coupling)

add_executable(exchange exchange.cpp)
find_package(Threads REQUIRED)
target_link_libraries(exchange PRIVATE winnow_client_static Threads::Threads)
winnow_target_defaults(exchange)

add_executable(cfd_timing cfd_timing.cpp)
target_link_libraries(cfd_timing PRIVATE winnow_cfd)
winnow_target_defaults(cfd_timing)

# Numbers another back end must reproduce (scripts/gpu-check, scripts/compare_backends.py).
add_executable(backend_fingerprint backend_fingerprint.cpp)
target_include_directories(backend_fingerprint PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(backend_fingerprint PRIVATE winnow_formats)
winnow_target_defaults(backend_fingerprint)

# The scale study's beds (bench/scale drives it).
add_executable(scale_bed scale_bed.cpp)
target_link_libraries(scale_bed PRIVATE winnow_formats)
winnow_target_defaults(scale_bed)

# The built-in CFD solver on a fluidized bed's grid (docs/cfd.md, "Performance").
add_executable(cfd_bed_timing cfd_bed_timing.cpp)
target_link_libraries(cfd_bed_timing PRIVATE winnow_cfd winnow_coupling)
winnow_target_defaults(cfd_bed_timing)

# The pair kernel alone on dem_bed's settled bed (docs/performance.md).
add_executable(pair_kernel pair_kernel.cpp)
target_link_libraries(pair_kernel PRIVATE winnow_formats)
winnow_target_defaults(pair_kernel)
