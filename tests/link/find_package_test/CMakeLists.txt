# An outside project, as a CFD code would write it: find the installed Winnow
# client library and link it. Configured and built by the FindPackage test
# (find_package_test.cmake) against a temporary install prefix.
cmake_minimum_required(VERSION 3.22)
project(winnow_find_package_test LANGUAGES C)

find_package(winnow 0.1 REQUIRED)

add_executable(uses_shared main.c)
target_link_libraries(uses_shared PRIVATE winnow::client)
add_executable(uses_static main.c)
target_link_libraries(uses_static PRIVATE winnow::client_static)
