add_subdirectory(protocol)
# Kernel files: compiled by nvcc in a CUDA build, by g++ (OpenMP) otherwise.
set(WINNOW_KERNEL_FILES
  core/device_memory.cpp
  dem/particles.cpp
  dem/neighbor_list.cpp
  dem/contact_forces.cpp
  dem/integrator.cpp
  dem/diagnostics.cpp
  dem/wall_contacts.cpp
  dem/outlet_removal.cpp
  dem/particle_gather.cpp
  coupling/fluid_force.cpp
  coupling/particle_bins.cpp
  coupling/particle_void_fraction.cpp
  coupling/cell_coupling.cpp)
winnow_kernel_sources(${WINNOW_KERNEL_FILES})

add_library(winnow_dem STATIC
  ${WINNOW_KERNEL_FILES}
  dem/material.cpp
  dem/insertion.cpp
  dem/size_distribution.cpp
  dem/time_step.cpp
  dem/mesh_walls.cpp
  dem/dem_state_view.cpp
  core/machine_memory.cpp
  coupling/cell_locator.cpp
  coupling/fluid_field.cpp
  coupling/fluid_coupling.cpp
  dem/dem_system.cpp)
if(WINNOW_DEVICE_CHECK)
  target_sources(winnow_dem PRIVATE core/device_arena.cpp)
  target_compile_definitions(winnow_dem PUBLIC WINNOW_DEVICE_CHECK=1)
endif()
target_include_directories(winnow_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(winnow_dem PUBLIC OpenMP::OpenMP_CXX fmt::fmt)
winnow_target_defaults(winnow_dem)
if(WINNOW_CUDA)
  target_compile_definitions(winnow_dem PUBLIC WINNOW_CUDA_BUILD=1)
  target_link_libraries(winnow_dem PUBLIC CUDA::cudart)
  set_target_properties(winnow_dem PROPERTIES CUDA_SEPARABLE_COMPILATION OFF POSITION_INDEPENDENT_CODE ON)
else()
  # Thrust's OpenMP back end (Debian libthrust-dev); CUDA builds use the toolkit's CCCL.
  target_compile_definitions(winnow_dem PUBLIC THRUST_DEVICE_SYSTEM=THRUST_DEVICE_SYSTEM_OMP)
endif()

add_library(winnow_io STATIC
  io/case_file.cpp
  io/shared_tables.cpp
  io/toml_reader.cpp
  io/vtk_writer.cpp
  io/progress.cpp
  io/dem_run.cpp
  io/frame_writer.cpp
  io/checkpoint.cpp
  io/section_file.cpp
  io/atomic_file.cpp
  io/outlet_log.cpp
  io/csv_rows.cpp
  io/stl_reader.cpp
  io/timing_report.cpp
  io/memory_usage.cpp
  io/memory_estimate.cpp
  io/placement_check.cpp
  io/instability_advice.cpp)
target_include_directories(winnow_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(winnow_io PUBLIC winnow_dem tomlplusplus::tomlplusplus fmt::fmt)
winnow_target_defaults(winnow_io)

# The DEM server side of the coupling link (`winnow dem serve`).
add_library(winnow_server STATIC
  protocol/link_connection.cpp
  protocol/dem_server.cpp)
target_include_directories(winnow_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(winnow_server PUBLIC winnow_io winnow_protocol fmt::fmt)
winnow_target_defaults(winnow_server)
add_subdirectory(cfd)

# `winnow run`: the coupled driver (the DEM server as a child process, the
# built-in CFD solver as its client through the C library).
add_library(winnow_run STATIC
  io/cfd_case.cpp
  io/coupled_run.cpp
  io/fluid_monitors.cpp
  io/server_process.cpp
  io/coupled_timing.cpp
  io/fluid_checkpoint.cpp)
target_include_directories(winnow_run PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(winnow_run PUBLIC winnow_io winnow_cfd winnow_client_static fmt::fmt tomlplusplus::tomlplusplus)
target_compile_definitions(winnow_run PRIVATE WINNOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
winnow_target_defaults(winnow_run)
