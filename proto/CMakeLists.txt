# modalfold_proto: C++ generated at build time from proto/modalfold/v1/*.proto by protoc and
# grpc_cpp_plugin (never committed). Include as "modalfold/v1/scene.pb.h".
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG QUIET)
if(gRPC_FOUND)
  set(MODALFOLD_GRPCPP_TARGET gRPC::grpc++)
  set(MODALFOLD_GRPC_PLUGIN $<TARGET_FILE:gRPC::grpc_cpp_plugin>)
else()
  # Fallback for distributions without gRPC's CMake package.
  pkg_check_modules(GRPCPP REQUIRED IMPORTED_TARGET grpc++)
  find_program(MODALFOLD_GRPC_PLUGIN grpc_cpp_plugin REQUIRED)
  set(MODALFOLD_GRPCPP_TARGET PkgConfig::GRPCPP)
endif()

set(MODALFOLD_PROTO_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
set(MODALFOLD_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${MODALFOLD_PROTO_OUT})

# Messages only (.pb) and messages + service stubs (.pb + .grpc.pb).
set(MODALFOLD_PROTO_MESSAGES modalfold/v1/scene.proto modalfold/v1/storage.proto)
set(MODALFOLD_PROTO_SERVICES modalfold/v1/service.proto)

set(MODALFOLD_PROTO_SOURCES)
set(MODALFOLD_PROTO_HEADERS)
set(MODALFOLD_PROTO_FILES)
foreach(proto IN LISTS MODALFOLD_PROTO_MESSAGES MODALFOLD_PROTO_SERVICES)
  get_filename_component(dir ${proto} DIRECTORY)
  get_filename_component(stem ${proto} NAME_WE)
  set(base ${MODALFOLD_PROTO_OUT}/${dir}/${stem})
  set(outputs ${base}.pb.cc ${base}.pb.h)
  set(args --proto_path=${MODALFOLD_PROTO_ROOT} --cpp_out=${MODALFOLD_PROTO_OUT})
  if(proto IN_LIST MODALFOLD_PROTO_SERVICES)
    list(APPEND outputs ${base}.grpc.pb.cc ${base}.grpc.pb.h)
    list(APPEND args --grpc_out=${MODALFOLD_PROTO_OUT} --plugin=protoc-gen-grpc=${MODALFOLD_GRPC_PLUGIN})
  endif()
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND protobuf::protoc ${args} ${MODALFOLD_PROTO_ROOT}/${proto}
    DEPENDS ${MODALFOLD_PROTO_ROOT}/${proto} protobuf::protoc
    COMMENT "protoc ${proto}"
    VERBATIM)
  list(APPEND MODALFOLD_PROTO_SOURCES ${outputs})
  list(FILTER outputs INCLUDE REGEX "\\.h$")
  list(APPEND MODALFOLD_PROTO_HEADERS ${outputs})
  list(APPEND MODALFOLD_PROTO_FILES ${MODALFOLD_PROTO_ROOT}/${proto})
endforeach()
# For cmake/install.cmake: the generated headers and the .proto files they come from.
set(MODALFOLD_PROTO_HEADERS ${MODALFOLD_PROTO_HEADERS} PARENT_SCOPE)
set(MODALFOLD_PROTO_FILES ${MODALFOLD_PROTO_FILES} PARENT_SCOPE)

add_library(modalfold_proto STATIC ${MODALFOLD_PROTO_SOURCES})
target_include_directories(modalfold_proto SYSTEM PUBLIC
  $<BUILD_INTERFACE:${MODALFOLD_PROTO_OUT}> $<INSTALL_INTERFACE:include/modalfold>)
target_link_libraries(modalfold_proto PUBLIC protobuf::libprotobuf ${MODALFOLD_GRPCPP_TARGET})
