# One target per folder, each linking only the layers below it
# (docs/architecture.md, "Layers"):
#
#   core ─► dem ─► coupling ─┐
#   core ─► cfd ─────────────┴─► formats ─┬─► server  (with link)
#                                         └─► drivers (with link)
#   link: the C99 wire library and client, nothing of Winnow's
#
# Include roots follow the links (cmake/WinnowLayers.cmake), so an upward
# #include does not compile.
include(${PROJECT_SOURCE_DIR}/cmake/WinnowLayers.cmake)

add_subdirectory(link)

# The portable parallel layer: device memory, the launch primitive and the
# CCCL wrappers (headers), the machine's and the process's memory.
# Everything that runs kernels links it; it links nothing of Winnow's.
set(WINNOW_CORE_KERNEL_FILES core/device_memory.cpp)
winnow_kernel_sources(${WINNOW_CORE_KERNEL_FILES})
add_library(winnow_core STATIC ${WINNOW_CORE_KERNEL_FILES} core/machine_memory.cpp core/memory_usage.cpp)
if(WINNOW_DEVICE_CHECK)
  target_sources(winnow_core PRIVATE core/device_arena.cpp)
  target_compile_definitions(winnow_core PUBLIC WINNOW_DEVICE_CHECK=1)
endif()
winnow_layer_includes(winnow_core core)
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

# A device library: kernel files (compiled by nvcc in a CUDA build, by g++
# with OpenMP otherwise) and host files, on the layers it links.
function(winnow_device_library target layer)
  cmake_parse_arguments(arg "" "" "KERNELS;HOST;LINKS" ${ARGN})
  winnow_kernel_sources(${arg_KERNELS})
  add_library(${target} STATIC ${arg_KERNELS} ${arg_HOST})
  winnow_layer_includes(${target} ${layer})
  target_link_libraries(${target} PUBLIC ${arg_LINKS})
  winnow_target_defaults(${target})
  if(WINNOW_CUDA)
    set_target_properties(${target} PROPERTIES CUDA_SEPARABLE_COMPILATION OFF POSITION_INDEPENDENT_CODE ON)
  endif()
endfunction()
# The particle solver (docs/dem-physics.md).
winnow_device_library(winnow_dem dem
  KERNELS dem/particles.cpp dem/neighbor_list.cpp dem/contact_forces.cpp dem/integrator.cpp
          dem/diagnostics.cpp dem/wall_contacts.cpp dem/outlet_removal.cpp dem/particle_gather.cpp
          dem/mesh_near_triangles.cpp
  HOST dem/material.cpp dem/insertion.cpp dem/size_distribution.cpp dem/time_step.cpp
       dem/mesh_walls.cpp dem/dem_state_view.cpp dem/dem_system.cpp
  LINKS winnow_core)

# The DEM side of CFD-DEM (docs/coupling.md): it reads the fluid field a CFD
# code sends and writes the particles' forces through the DEM's force hook.
winnow_device_library(winnow_coupling coupling
  KERNELS coupling/fluid_force.cpp coupling/particle_bins.cpp coupling/particle_void_fraction.cpp
          coupling/cell_coupling.cpp
  HOST coupling/cell_locator.cpp coupling/fluid_field.cpp coupling/fluid_coupling.cpp
  LINKS winnow_dem)

# The built-in CFD solver (docs/cfd.md): core only, it knows nothing of particles.
add_subdirectory(cfd)

# Files in and out: case files (TOML), STL, VTK frames, checkpoints, CSV logs,
# timing reports, and what a run prints (progress line, placement warnings,
# instability advice).
add_library(winnow_formats STATIC
  formats/case_file.cpp formats/shared_tables.cpp formats/toml_reader.cpp formats/memory_estimate.cpp
  formats/cfd_case.cpp formats/stl_reader.cpp formats/vtk_writer.cpp formats/frame_writer.cpp
  formats/checkpoint.cpp formats/fluid_checkpoint.cpp formats/section_file.cpp formats/atomic_file.cpp
  formats/csv_rows.cpp formats/outlet_log.cpp formats/wall_load_log.cpp formats/timing_report.cpp formats/progress.cpp
  formats/placement_check.cpp formats/instability_advice.cpp)
winnow_layer_includes(winnow_formats formats)
target_link_libraries(winnow_formats PUBLIC winnow_coupling winnow_cfd tomlplusplus::tomlplusplus fmt::fmt)
winnow_target_defaults(winnow_formats)

# The DEM server side of the coupling link (`winnow dem serve`).
add_library(winnow_server STATIC server/link_connection.cpp server/dem_server.cpp)
winnow_layer_includes(winnow_server server)
target_link_libraries(winnow_server PUBLIC winnow_formats winnow_client_static fmt::fmt)
winnow_target_defaults(winnow_server)

# The run drivers: `winnow dem run`, and `winnow run` (the DEM server as a
# child process, the built-in CFD solver as its client through the C library).
add_library(winnow_drivers STATIC
  drivers/dem_run.cpp drivers/coupled_run.cpp drivers/fluid_monitors.cpp drivers/server_process.cpp
  drivers/coupled_timing.cpp)
winnow_layer_includes(winnow_drivers drivers)
target_link_libraries(winnow_drivers PUBLIC winnow_formats winnow_client_static fmt::fmt tomlplusplus::tomlplusplus)
target_compile_definitions(winnow_drivers PRIVATE WINNOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
winnow_target_defaults(winnow_drivers)

set(winnow_above_core winnow_dem winnow_coupling winnow_cfd winnow_formats winnow_server winnow_drivers)
winnow_forbid_links(winnow_core ${winnow_above_core} winnow_client_static)
winnow_forbid_links(winnow_dem winnow_coupling winnow_cfd winnow_formats winnow_server winnow_drivers winnow_client_static)
winnow_forbid_links(winnow_coupling winnow_cfd winnow_formats winnow_server winnow_drivers winnow_client_static)
winnow_forbid_links(winnow_cfd winnow_dem winnow_coupling winnow_formats winnow_server winnow_drivers winnow_client_static)
winnow_forbid_links(winnow_formats winnow_server winnow_drivers winnow_client_static)
winnow_forbid_links(winnow_server winnow_drivers)
winnow_forbid_links(winnow_drivers winnow_server)
foreach(client winnow_client winnow_client_static)
  winnow_forbid_links(${client} winnow_core ${winnow_above_core})
endforeach()
