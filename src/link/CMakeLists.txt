# The coupling link (docs/protocol.md): wire format, socket transports and the
# C client library, in C99 so that CFD codes in C, C++ and Fortran can link it
# without a C++ runtime. One set of sources, two libraries:
#   winnow_client_static: for the DEM server, `winnow run` and the tests,
#     which also use the internal wire/transport API (link/wire.h,
#     link/transport.h);
#   winnow_client (shared, soname libwinnow_client.so.1): for CFD codes; only
#     the WINNOW_API functions of include/winnow/client.h are exported.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(WINNOW_LINK_SOURCES wire.c transport.c token.c client.c)

function(winnow_link_defaults target)
  set_target_properties(${target} PROPERTIES
    C_STANDARD 99
    C_STANDARD_REQUIRED ON
    C_EXTENSIONS OFF
    C_VISIBILITY_PRESET hidden
    POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:C>:-Wall -Wextra>)
  # The one place the version is written is project() in CMakeLists.txt;
  # winnow_version() hands it to the winnow command, the server and clients.
  target_compile_definitions(${target} PRIVATE WINNOW_VERSION_STRING="${PROJECT_VERSION}")
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endfunction()

add_library(winnow_client_static STATIC ${WINNOW_LINK_SOURCES})
winnow_link_defaults(winnow_client_static)
# The internal headers (link/wire.h, link/transport.h) are for this
# build's own targets only, never installed.
winnow_layer_includes(winnow_client_static link)
set_target_properties(winnow_client_static PROPERTIES OUTPUT_NAME winnow_client EXPORT_NAME client_static)

add_library(winnow_client SHARED ${WINNOW_LINK_SOURCES})
winnow_link_defaults(winnow_client)
target_include_directories(winnow_client PRIVATE ${PROJECT_BINARY_DIR}/include-roots/link)
set_target_properties(winnow_client PROPERTIES VERSION 1.0.0 SOVERSION 1 EXPORT_NAME client)

# Install: the public header, both libraries, and a CMake package so that an
# outside project does find_package(winnow) and links winnow::client.
install(FILES ${PROJECT_SOURCE_DIR}/include/winnow/client.h ${PROJECT_SOURCE_DIR}/include/winnow/winnow.f90
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/winnow COMPONENT winnow_client)
install(TARGETS winnow_client winnow_client_static EXPORT winnowTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT winnow_client
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT winnow_client
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT winnow_client)
set(WINNOW_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/winnow)
install(EXPORT winnowTargets NAMESPACE winnow:: FILE winnowTargets.cmake
        DESTINATION ${WINNOW_CMAKE_DIR} COMPONENT winnow_client)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/winnowConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/winnowConfig.cmake INSTALL_DESTINATION ${WINNOW_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/winnowConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/winnowConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/winnowConfigVersion.cmake
        DESTINATION ${WINNOW_CMAKE_DIR} COMPONENT winnow_client)
