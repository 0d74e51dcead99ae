# Tests of the coupling link (docs/protocol.md): wire format, transports and
# the C client library against a fake server; a strict-C99 compile check of
# the public header; find_package(winnow) from an outside project; and a
# bounded libFuzzer run over the decoders.
find_package(Threads REQUIRED)

add_executable(winnow_link_tests test_wire.cpp test_transport.cpp test_client.cpp)
target_link_libraries(winnow_link_tests PRIVATE winnow_client_static GTest::gtest_main Threads::Threads)
set_target_properties(winnow_link_tests PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
target_compile_definitions(winnow_link_tests PRIVATE WINNOW_PROJECT_VERSION="${PROJECT_VERSION}")
winnow_target_defaults(winnow_link_tests)
# Every socket wait in these tests has its own timeout of seconds; the ctest
# TIMEOUT only catches what slipped through.
gtest_discover_tests(winnow_link_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)

# client.h as strict C99, linked against the shared library: every
# WINNOW_API function must be exported by it. Built with the tests.
add_executable(winnow_client_c_compile client_c_compile.c)
target_link_libraries(winnow_client_c_compile PRIVATE winnow_client)
set_target_properties(winnow_client_c_compile PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(winnow_client_c_compile PRIVATE -Wall -Wextra -Werror -pedantic)
add_dependencies(winnow_link_tests winnow_client_c_compile)

# Installs the client component into a scratch prefix and builds an outside
# project against it with find_package(winnow).
add_test(NAME FindPackage.OutsideProject
         COMMAND ${CMAKE_COMMAND}
                 -DBUILD_DIR=${CMAKE_BINARY_DIR}
                 -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/find_package_test
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/find_package_work
                 -DGENERATOR=${CMAKE_GENERATOR}
                 -DC_COMPILER=${CMAKE_C_COMPILER}
                 -DNM=${CMAKE_NM}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/find_package_test.cmake)
set_tests_properties(FindPackage.OutsideProject PROPERTIES TIMEOUT 120)

# About 30 s of fuzzing; fails (does not skip) when clang is missing, since
# scripts/setup installs it.
add_test(NAME ProtocolFuzz.DecoderSurvives
         COMMAND ${PROJECT_SOURCE_DIR}/fuzz/run_fuzz.sh 30 ${CMAKE_CURRENT_BINARY_DIR}/fuzz_work)
set_tests_properties(ProtocolFuzz.DecoderSurvives PROPERTIES TIMEOUT 180)
