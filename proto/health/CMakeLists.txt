# modalfold_health_proto: C++ messages and stubs of grpc.health.v1 (proto/grpc/health/v1),
# generated at build time by protoc and grpc_cpp_plugin. A separate small library so the
# client's health check does not depend on what the main proto library generates.
# Included from client/CMakeLists.txt (guarded), or from proto/CMakeLists.txt if it prefers.
if(TARGET modalfold_health_proto)
  return()
endif()

find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG QUIET)
if(gRPC_FOUND)
  set(_health_grpcpp gRPC::grpc++)
  set(_health_plugin $<TARGET_FILE:gRPC::grpc_cpp_plugin>)
else()
  # Same fallback as proto/CMakeLists.txt for distributions without gRPC's CMake package.
  pkg_check_modules(HEALTH_GRPCPP REQUIRED IMPORTED_TARGET grpc++)
  find_program(_health_plugin grpc_cpp_plugin REQUIRED)
  set(_health_grpcpp PkgConfig::HEALTH_GRPCPP)
endif()

set(_health_proto_root ${PROJECT_SOURCE_DIR}/proto)
set(_health_proto ${_health_proto_root}/grpc/health/v1/health.proto)
set(_health_gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(_health_outputs
  ${_health_gen}/grpc/health/v1/health.pb.h
  ${_health_gen}/grpc/health/v1/health.pb.cc
  ${_health_gen}/grpc/health/v1/health.grpc.pb.h
  ${_health_gen}/grpc/health/v1/health.grpc.pb.cc)

add_custom_command(
  OUTPUT ${_health_outputs}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_health_gen}
  COMMAND protobuf::protoc
    --proto_path=${_health_proto_root}
    --cpp_out=${_health_gen}
    --grpc_out=${_health_gen}
    --plugin=protoc-gen-grpc=${_health_plugin}
    ${_health_proto}
  DEPENDS ${_health_proto} protobuf::protoc
  COMMENT "protoc: grpc/health/v1/health.proto"
  VERBATIM)

add_library(modalfold_health_proto STATIC ${_health_outputs})
# Private to the client library's sources: no installed header includes these.
target_include_directories(modalfold_health_proto SYSTEM PUBLIC $<BUILD_INTERFACE:${_health_gen}>)
target_link_libraries(modalfold_health_proto PUBLIC protobuf::libprotobuf ${_health_grpcpp})
