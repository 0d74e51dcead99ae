find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(winnow_tests
  test_impacts.cpp
  test_rolling.cpp
  test_linear_contact.cpp
  test_jkr_cohesion.cpp
  test_wall_contacts.cpp
  test_conservation.cpp
  test_neighbor_search.cpp
  test_neighbor_append.cpp
  test_mesh_near_triangles.cpp
  test_case_file.cpp
  test_vtk.cpp
  test_walls_and_materials.cpp
  test_checkpoint.cpp
  test_periodic.cpp
  test_outlets.cpp
  test_wall_load.cpp
  test_insertion.cpp
  test_mesh_walls.cpp
  test_size_distribution.cpp
  test_cell_locator.cpp
  test_fluid_coupling.cpp
  test_cases.cpp
  test_drag_law.cpp
  test_void_fraction.cpp
  test_cell_coupling.cpp
  test_fixed_bed.cpp
  test_link.cpp
  test_coupled_run.cpp
  test_coupled_restart.cpp
  test_instability_advice.cpp
  test_fluidization.cpp
  test_device_discipline.cpp
  test_transfer_budget.cpp
  test_progress.cpp
  test_timing_report.cpp
  test_large_bed.cpp)
target_link_libraries(winnow_tests PRIVATE winnow_server winnow_drivers GTest::gtest_main)
# test_link.cpp runs the server and the example client as separate processes.
add_dependencies(winnow_tests winnow prescribed_flow)
target_compile_definitions(winnow_tests PRIVATE WINNOW_BINARY="$<TARGET_FILE:winnow>"
                                               WINNOW_EXAMPLE_CLIENT="$<TARGET_FILE:prescribed_flow>")
target_compile_definitions(winnow_tests PRIVATE WINNOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(WINNOW_FORTRAN)
  add_dependencies(winnow_tests prescribed_flow_fortran)
  target_compile_definitions(winnow_tests PRIVATE WINNOW_FORTRAN_EXAMPLE_CLIENT="$<TARGET_FILE:prescribed_flow_fortran>")
endif()
winnow_target_defaults(winnow_tests)
# ctest -j runs several multi-threaded tests at once, more threads than
# cores: libgomp's default wait (spin, then sleep) then makes a thread that
# waits at a barrier spin on the core its teammate needs, and a test's time
# turns into a lottery (two 2-thread cavity runs at once on the 2-core
# development machine: 5.7 s one time, 128.8 s the next; passive: 2.6 s
# every time; docs/performance.md, 2026-12-25). Tests wait passively, as
# the coupled processes already do (apps/winnow.cpp).
set(WINNOW_TEST_ENVIRONMENT "OMP_WAIT_POLICY=passive")
gtest_discover_tests(winnow_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${WINNOW_TEST_ENVIRONMENT}")
add_subdirectory(link)
add_subdirectory(cfd)
add_subdirectory(layers)
add_subdirectory(openfoam)

# The layers of docs/architecture.md, by the #include lines of src/ (a
# forbidden include fails it, naming file and line); src/CMakeLists.txt
# refuses a forbidden link at configure time, and tests/layers shows that
# an upward include does not compile.
add_test(NAME Architecture.LayersIncludeOnlyWhatIsBelow
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py ${PROJECT_SOURCE_DIR}/src)
set_tests_properties(Architecture.LayersIncludeOnlyWhatIsBelow PROPERTIES TIMEOUT 60)

# scripts/gpu-check's dry run at small sizes: every step but the GPU ones
# (the back-end comparison is exercised against a perturbed CPU run).
add_test(NAME GpuCheck.DryRunQuick
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/gpu-check ${CMAKE_BINARY_DIR}/gpu_check_dry --dry-run --quick
                 --cpu-build ${CMAKE_BINARY_DIR} --cuda-build ${CMAKE_BINARY_DIR})
set_tests_properties(GpuCheck.DryRunQuick PROPERTIES TIMEOUT 300
                     PASS_REGULAR_EXPRESSION "PASS compare_backends.*finished in [0-9]+ s with 0 failed step")

# scripts/validate on its quickest case, into the build folder: the report's
# driver, its tables and plots cannot rot unseen (the committed report in
# docs/validation/ is made by the whole run). Not in the device-check and
# sanitizer runs: the tests it runs are run there on their own.
add_test(NAME Validation.ContactReportIsWrittenAndPasses
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/validate --only contact --force
                 --build ${CMAKE_BINARY_DIR} --out ${CMAKE_BINARY_DIR}/validation_check)
set_tests_properties(Validation.ContactReportIsWrittenAndPasses PROPERTIES TIMEOUT 300
                     PASS_REGULAR_EXPRESSION "validate: contact: pass")
