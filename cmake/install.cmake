# cmake --install: the daemon and the CLI, the remote client library with its headers and the
# generated proto headers, a CMake package (find_package(modalfold CONFIG) -> modalfold::client)
# and a pkg-config file (modalfold.pc), the systemd unit and its default settings.
# Two components, which CPack makes two .debs of (cmake/package.cmake): Runtime (programs,
# unit, settings) and Development (library, headers, package files).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# Headers live under include/modalfold/ and are included as in the source tree
# ("client/client.h", "modalfold/v1/service.pb.h"), so one -I serves both.
# Literal, as the targets' INSTALL_INTERFACE include directories name it.
set(MODALFOLD_INCLUDE_DIR include/modalfold)
set(MODALFOLD_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/modalfold)
set(MODALFOLD_PKGCONFIG_DIR ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

install(TARGETS modalfoldd modalfold RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT Runtime)

# The client and the static libraries it needs (a static library's dependencies go with it).
set_target_properties(modalfold_client PROPERTIES EXPORT_NAME client)
set_target_properties(modalfold_proto PROPERTIES EXPORT_NAME proto)
set_target_properties(modalfold_health_proto PROPERTIES EXPORT_NAME health_proto)
set_target_properties(modalfold_common PROPERTIES EXPORT_NAME common)
set_target_properties(modalfold_ids PROPERTIES EXPORT_NAME ids)
install(TARGETS modalfold_client modalfold_proto modalfold_health_proto modalfold_common modalfold_ids
        EXPORT modalfoldTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT Development
        INCLUDES DESTINATION ${MODALFOLD_INCLUDE_DIR})
install(FILES ${PROJECT_SOURCE_DIR}/client/client.h ${PROJECT_SOURCE_DIR}/client/rpc_status.h
        DESTINATION ${MODALFOLD_INCLUDE_DIR}/client COMPONENT Development)
install(FILES ${PROJECT_SOURCE_DIR}/core/common/status.h
        DESTINATION ${MODALFOLD_INCLUDE_DIR}/core/common COMPONENT Development)
install(FILES ${MODALFOLD_PROTO_HEADERS}
        DESTINATION ${MODALFOLD_INCLUDE_DIR}/modalfold/v1 COMPONENT Development)
# The .proto files too: other languages generate their own stubs from them.
install(FILES ${MODALFOLD_PROTO_FILES}
        DESTINATION ${CMAKE_INSTALL_DATADIR}/modalfold/proto/modalfold/v1 COMPONENT Development)

install(EXPORT modalfoldTargets NAMESPACE modalfold:: DESTINATION ${MODALFOLD_CMAKE_DIR}
        COMPONENT Development)
# As proto/ found it (its result is scoped to that folder): the package's users find it alike.
find_package(gRPC CONFIG QUIET)
if(gRPC_FOUND)
  set(MODALFOLD_GRPC_CONFIG TRUE)
else()
  set(MODALFOLD_GRPC_CONFIG FALSE)
endif()
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/modalfoldConfig.cmake.in
                              ${CMAKE_BINARY_DIR}/modalfoldConfig.cmake
                              INSTALL_DESTINATION ${MODALFOLD_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/modalfoldConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/modalfoldConfig.cmake ${CMAKE_BINARY_DIR}/modalfoldConfigVersion.cmake
        DESTINATION ${MODALFOLD_CMAKE_DIR} COMPONENT Development)

file(RELATIVE_PATH MODALFOLD_PC_TO_PREFIX ${CMAKE_INSTALL_PREFIX}/${MODALFOLD_PKGCONFIG_DIR}
     ${CMAKE_INSTALL_PREFIX})
string(REGEX REPLACE "/$" "" MODALFOLD_PC_TO_PREFIX "${MODALFOLD_PC_TO_PREFIX}")
configure_file(${CMAKE_CURRENT_LIST_DIR}/modalfold.pc.in ${CMAKE_BINARY_DIR}/modalfold.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/modalfold.pc DESTINATION ${MODALFOLD_PKGCONFIG_DIR}
        COMPONENT Development)

# The systemd unit (deploy/modalfoldd.service, ExecStart pointed at the installed daemon) and
# its settings file, written at install time so that `cmake --install --prefix` is honoured.
install(CODE "set(MODALFOLD_SOURCE_DIR \"${PROJECT_SOURCE_DIR}\")
set(MODALFOLD_BINARY_DIR \"${CMAKE_BINARY_DIR}\")
set(MODALFOLD_BINDIR \"${CMAKE_INSTALL_BINDIR}\")"
        COMPONENT Runtime)
install(SCRIPT ${CMAKE_CURRENT_LIST_DIR}/install_service_files.cmake COMPONENT Runtime)
