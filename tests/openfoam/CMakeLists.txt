# winnowFoam, the OpenFOAM v1912 solver coupled to the DEM server (issue 7,
# adapters/openfoam). The first test builds it (adapters/openfoam/build: it
# installs Debian's `openfoam` and fetches its source package for the headers
# when they are missing, so it needs Debian's archive the first time); the
# second runs the coupled bed serially and on 2 MPI ranks and checks the
# numbers (check_coupling.py says which). -DWINNOW_OPENFOAM_TESTS=OFF leaves
# both out on a machine without OpenFOAM.
option(WINNOW_OPENFOAM_TESTS "Build and test the OpenFOAM adapter (winnowFoam)" ON)
if(NOT WINNOW_OPENFOAM_TESTS)
  return()
endif()

set(openfoam_env WINNOW_BUILD=${CMAKE_BINARY_DIR})
add_test(NAME OpenFoam.BuildWinnowFoam COMMAND ${PROJECT_SOURCE_DIR}/adapters/openfoam/build)
set_tests_properties(OpenFoam.BuildWinnowFoam PROPERTIES
  FIXTURES_SETUP winnow_foam TIMEOUT 1800 ENVIRONMENT "${openfoam_env}")

add_test(NAME OpenFoam.BubblingBedSerialAndTwoRanks
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_coupling.py
          --root ${PROJECT_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/bubbling_bed --steps 30)
set_tests_properties(OpenFoam.BubblingBedSerialAndTwoRanks PROPERTIES
  FIXTURES_REQUIRED winnow_foam TIMEOUT 1800 ENVIRONMENT "${openfoam_env}")

# The gas-solid cyclone tutorial (cases/cyclone) coupled, serially, on its
# coarse mesh: a few dozen CFD steps; check_cyclone.py says what it checks.
add_test(NAME OpenFoam.CycloneCoupledSerial
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_cyclone.py
          --root ${PROJECT_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/cyclone --steps 60)
set_tests_properties(OpenFoam.CycloneCoupledSerial PROPERTIES
  FIXTURES_REQUIRED winnow_foam TIMEOUT 900 ENVIRONMENT "${openfoam_env}")

# winnowFoam's packed bed below minimum fluidization and U_mf against Wen-Yu
# (the bed of tests/test_fluidization.cpp on tests/openfoam/fluidized_bed).
add_test(NAME OpenFoam.PackedBedMinimumFluidization
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_fluidization.py
          --root ${PROJECT_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/packed_bed)
set_tests_properties(OpenFoam.PackedBedMinimumFluidization PROPERTIES
  FIXTURES_REQUIRED winnow_foam TIMEOUT 1800 ENVIRONMENT "${openfoam_env}")

# The large fluidized bed (cases/large_bed) made narrow (5,184 spheres),
# settled, and fluidized for 20 CFD steps by winnowFoam on 2 MPI ranks with a
# connection per rank, as its README runs it; check_large_bed.py says what
# it checks.
add_test(NAME OpenFoam.LargeBedNarrowTwoRanksDirect
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_large_bed.py
          --root ${PROJECT_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/large_bed)
set_tests_properties(OpenFoam.LargeBedNarrowTwoRanksDirect PROPERTIES
  FIXTURES_REQUIRED winnow_foam TIMEOUT 1200 ENVIRONMENT "${openfoam_env}")
