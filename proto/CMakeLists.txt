# modalfold_proto: C++ generated at build time from proto/modalfold/v1/*.proto by protoc and
# grpc_cpp_plugin (never committed). Include as "modalfold/v1/scene.pb.h".
modalfold_add_proto_library(modalfold_proto
  ROOT ${CMAKE_CURRENT_SOURCE_DIR}
  OUT ${CMAKE_CURRENT_BINARY_DIR}/generated
  INSTALL_INCLUDE include/modalfold
  MESSAGES modalfold/v1/scene.proto modalfold/v1/storage.proto
  SERVICES modalfold/v1/service.proto)
# For cmake/install.cmake: the generated headers and the .proto files they come from.
set(MODALFOLD_PROTO_HEADERS ${modalfold_proto_HEADERS} PARENT_SCOPE)
set(MODALFOLD_PROTO_FILES ${modalfold_proto_PROTO_FILES} PARENT_SCOPE)
