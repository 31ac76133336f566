# modalfold_health_proto: C++ messages and stubs of grpc.health.v1 (proto/grpc/health/v1),
# generated at build time. A separate small library so the client's health check does not
# depend on what the main proto library generates.
# Included from client/CMakeLists.txt (guarded), or from proto/CMakeLists.txt if it prefers.
if(TARGET modalfold_health_proto)
  return()
endif()

# Private to the client library's sources: no installed header includes these.
modalfold_add_proto_library(modalfold_health_proto
  ROOT ${PROJECT_SOURCE_DIR}/proto
  OUT ${CMAKE_CURRENT_BINARY_DIR}/gen
  SERVICES grpc/health/v1/health.proto)
