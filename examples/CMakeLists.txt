# Worked examples of the C client library (docs/protocol.md).
add_executable(prescribed_flow prescribed_flow/prescribed_flow.c)
target_link_libraries(prescribed_flow PRIVATE winnow_client_static)
set_target_properties(prescribed_flow PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
target_compile_options(prescribed_flow PRIVATE -Wall -Wextra)

# The same example in Fortran 2003, through the module of include/winnow/winnow.f90,
# linked against the shared library as an outside Fortran code would be.
if(WINNOW_FORTRAN)
  add_executable(prescribed_flow_fortran fortran_flow/prescribed_flow.f90 ${PROJECT_SOURCE_DIR}/include/winnow/winnow.f90)
  target_link_libraries(prescribed_flow_fortran PRIVATE winnow_client)
  set_target_properties(prescribed_flow_fortran PROPERTIES Fortran_MODULE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fortran_modules)
  target_compile_options(prescribed_flow_fortran PRIVATE -std=f2003 -Wall -Wextra -Werror)
endif()
