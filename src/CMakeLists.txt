add_subdirectory(protocol)

# The portable parallel layer (docs/architecture.md): device memory, the
# launch primitive and the CCCL wrappers (headers), the machine's memory.
# Everything that runs kernels links it; it links nothing of Winnow's.
set(WINNOW_CORE_KERNEL_FILES core/device_memory.cpp)
winnow_kernel_sources(${WINNOW_CORE_KERNEL_FILES})
add_library(winnow_core STATIC ${WINNOW_CORE_KERNEL_FILES} core/machine_memory.cpp)
if(WINNOW_DEVICE_CHECK)
  target_sources(winnow_core PRIVATE core/device_arena.cpp)
  target_compile_definitions(winnow_core PUBLIC WINNOW_DEVICE_CHECK=1)
endif()
target_include_directories(winnow_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(winnow_core PUBLIC OpenMP::OpenMP_CXX fmt::fmt)
winnow_target_defaults(winnow_core)
if(WINNOW_CUDA)
  target_compile_definitions(winnow_core PUBLIC WINNOW_CUDA_BUILD=1)
  target_link_libraries(winnow_core PUBLIC CUDA::cudart)
  set_target_properties(winnow_core PROPERTIES CUDA_SEPARABLE_COMPILATION OFF POSITION_INDEPENDENT_CODE ON)
else()
  # Thrust's OpenMP back end (Debian libthrust-dev); CUDA builds use the toolkit's CCCL.
  target_compile_definitions(winnow_core PUBLIC THRUST_DEVICE_SYSTEM=THRUST_DEVICE_SYSTEM_OMP)
endif()

# Kernel files: compiled by nvcc in a CUDA build, by g++ (OpenMP) otherwise.
set(WINNOW_KERNEL_FILES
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
  coupling/cell_locator.cpp
  coupling/fluid_field.cpp
  coupling/fluid_coupling.cpp
  dem/dem_system.cpp)
target_link_libraries(winnow_dem PUBLIC winnow_core)
winnow_target_defaults(winnow_dem)
if(WINNOW_CUDA)
  set_target_properties(winnow_dem PROPERTIES CUDA_SEPARABLE_COMPILATION OFF POSITION_INDEPENDENT_CODE ON)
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

# Layering (docs/architecture.md): a library links only the layers below
# it. A forbidden direct link stops the configuration (the #include rules
# are tests/check_layers.py's).
function(winnow_forbid_links target)
  get_target_property(links ${target} LINK_LIBRARIES)
  foreach(forbidden ${ARGN})
    if(forbidden IN_LIST links)
      message(FATAL_ERROR "${target} links ${forbidden}, a layer above it (docs/architecture.md)")
    endif()
  endforeach()
endfunction()
winnow_forbid_links(winnow_core winnow_dem winnow_cfd winnow_io winnow_server winnow_run)
winnow_forbid_links(winnow_cfd winnow_dem winnow_io winnow_server winnow_run)
winnow_forbid_links(winnow_dem winnow_cfd winnow_io winnow_server winnow_run)
