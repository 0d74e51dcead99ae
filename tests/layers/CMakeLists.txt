# The build itself holds the layers (cmake/WinnowLayers.cmake): probes built
# on demand (not part of `all`) in a layer's include roots. The allowed one
# must compile, the two that reach up must fail for the reason that they
# cannot find the header — so each negative test fails if the roots ever let
# an upward include through, and cannot pass by failing for something else.
function(winnow_layer_probe name source layer_target)
  add_library(${name} OBJECT EXCLUDE_FROM_ALL ${source})
  target_link_libraries(${name} PRIVATE ${layer_target})
endfunction()
winnow_layer_probe(layer_probe_allowed allowed_include.cpp winnow_dem)
winnow_layer_probe(layer_probe_upward upward_include.cpp winnow_dem)
winnow_layer_probe(layer_probe_cfd cfd_includes_dem.cpp winnow_cfd)

add_test(NAME Architecture.AllowedIncludeCompiles
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target layer_probe_allowed)
add_test(NAME Architecture.DemIncludingCouplingDoesNotCompile
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target layer_probe_upward)
add_test(NAME Architecture.CfdIncludingDemDoesNotCompile
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target layer_probe_cfd)
set_tests_properties(Architecture.AllowedIncludeCompiles PROPERTIES TIMEOUT 120)
# PASS_REGULAR_EXPRESSION: the build's exit status is not enough, the
# compiler must say the header was not found.
set_tests_properties(Architecture.DemIncludingCouplingDoesNotCompile PROPERTIES TIMEOUT 120
                     PASS_REGULAR_EXPRESSION "coupling/drag_law.hpp: No such file")
set_tests_properties(Architecture.CfdIncludingDemDoesNotCompile PROPERTIES TIMEOUT 120
                     PASS_REGULAR_EXPRESSION "dem/material.hpp: No such file")
