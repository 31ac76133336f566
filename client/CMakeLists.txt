# modalfold_client: the client library, remote calls only (gRPC, the generated proto code and
# its own code; installed as modalfold::client). modalfold_client_core: wire messages to core's
# types and mesh files to inline meshes. modalfold_embedded: a Client on an in-process server
# (links the whole service). modalfold: the CLI on all three, with the export library for files.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

# grpc.health.v1 stubs for Client::health() (libgrpc++ ships none).
if(NOT TARGET modalfold_health_proto)
  add_subdirectory(${PROJECT_SOURCE_DIR}/proto/health ${CMAKE_BINARY_DIR}/proto/health)
endif()
if(NOT TARGET modalfold_export AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/export/CMakeLists.txt)
  add_subdirectory(export)
endif()

add_library(modalfold_client STATIC)
target_sources(modalfold_client PRIVATE
  array_chunks.cpp
  client.cpp
  rpc_status.cpp
  wire_convert.cpp)
target_include_directories(modalfold_client PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/modalfold>)
target_link_libraries(modalfold_client
  PUBLIC modalfold_proto modalfold_common
  PRIVATE modalfold_ids modalfold_health_proto $<BUILD_INTERFACE:modalfold_warnings>)
add_library(modalfold::client ALIAS modalfold_client)

add_library(modalfold_client_core STATIC core_convert.cpp mesh_upload.cpp)
target_link_libraries(modalfold_client_core
  PUBLIC modalfold_client modalfold_scene modalfold_core
  PRIVATE modalfold_warnings)

add_library(modalfold_embedded STATIC embedded_client.cpp)
target_link_libraries(modalfold_embedded
  PUBLIC modalfold_client
  PRIVATE modalfold_server modalfold_warnings)

add_executable(modalfold)
target_sources(modalfold PRIVATE
  cli/cli_common.cpp
  cli/cmd_admin.cpp
  cli/cmd_design.cpp
  cli/cmd_extrapolate.cpp
  cli/cmd_modes.cpp
  cli/cmd_run.cpp
  cli/extrapolation_run.cpp
  cli/job_output.cpp
  cli/local_sheet.cpp
  cli/main.cpp
  cli/progress.cpp
  cli/run_outputs.cpp
  cli/scene_session.cpp
  cli/step_display.cpp
  cli/step_output.cpp)
target_link_libraries(modalfold PRIVATE
  modalfold_client_core modalfold_embedded modalfold_export CLI11::CLI11 nlohmann_json::nlohmann_json spdlog::spdlog
  modalfold_warnings)
set_target_properties(modalfold PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/client)
