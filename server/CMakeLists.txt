# modalfold_server: the gRPC service (thin adapters over core), session store, job runner;
# modalfoldd: the daemon, which only parses flags and wires them.
# modalfold_server_runtime: the service's concurrency and storage parts that need neither
# core nor gRPC (worker pool, job runner, durable files, ids), so CI can build and run their
# tests under ThreadSanitizer in minutes (deploy/tsan.sh --runtime).
# modalfold_ids: the session and job id formats, shared with the client library (which
# proposes session ids and routes job calls by them); the standard library only.
add_library(modalfold_ids STATIC ids.cpp)
target_include_directories(modalfold_ids PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(modalfold_ids PRIVATE $<BUILD_INTERFACE:modalfold_warnings>)

add_library(modalfold_server_runtime STATIC
  durable_file.cpp
  job_runner.cpp
  memory_budget.cpp
  touch_log.cpp
  worker_pool.cpp)
target_link_libraries(modalfold_server_runtime
  PUBLIC modalfold_common modalfold_ids modalfold_proto spdlog::spdlog
  PRIVATE modalfold_warnings)

add_library(modalfold_server STATIC)
target_sources(modalfold_server PRIVATE
  admission.cpp
  auth.cpp
  convert.cpp
  design_task.cpp
  embedded_server.cpp
  grpc_limits.cpp
  health_port_guard.cpp
  http2_request_meter.cpp
  listen_policy.cpp
  listen_sockets.cpp
  logging.cpp
  memory_estimate.cpp
  modalfold_server.cpp
  modalfold_service.cpp
  plaintext_credentials.cpp
  request_plans.cpp
  rpc_log.cpp
  server_options.cpp
  session_modes.cpp
  session_state.cpp
  session_store.cpp
  shutdown_signal.cpp
  status_mapping.cpp
  stored_modes.cpp
  stream_watchdog.cpp
  tenants.cpp)
# The default health-check service is part of grpc++ itself (EnableDefaultHealthCheckService);
# reflection is its own library, registered explicitly (InitProtoReflectionServerBuilderPlugin).
target_link_libraries(modalfold_server
  PUBLIC modalfold_server_runtime modalfold_scene modalfold_proto modalfold::grpcpp modalfold::grpcpp_reflection
  PRIVATE modalfold_warnings)

add_executable(modalfoldd main.cpp)
target_link_libraries(modalfoldd PRIVATE modalfold_server modalfold_warnings)
