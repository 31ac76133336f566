# server_test: unit tests of the server's parts, and the service end to end over an
# ephemeral loopback port (and the in-process channel) with the generated stubs.
find_program(MODALFOLD_OPENSSL openssl)

# grpc.health.v1 stubs for the health test (the library the client uses too).
if(NOT TARGET modalfold_health_proto)
  add_subdirectory(${PROJECT_SOURCE_DIR}/proto/health ${CMAKE_BINARY_DIR}/proto/health)
endif()

# server_runtime_test: the runtime's concurrency and storage (no core, no gRPC): the part
# CI also runs under ThreadSanitizer (deploy/tsan.sh --runtime).
modalfold_add_test(server_runtime_test WITHOUT_CORE
  SOURCES
    durable_file_test.cpp
    event_queue_test.cpp
    job_retention_test.cpp
    job_runner_test.cpp
    log_escape_test.cpp
    memory_budget_test.cpp
    test_support.cpp
    time_scale_test.cpp
    touch_log_test.cpp
    worker_pool_test.cpp
  LIBS modalfold_server_runtime)
# A bad MODALFOLD_TEST_TIME_SCALE ends a test program at its first bound with one line naming
# the variable and the value (tests/support/time_scale.h), instead of running other bounds.
add_test(NAME time_scale_refuses_a_bad_value
         COMMAND server_runtime_test --gtest_filter=TimeScale.BoundsAreStretchedByTheProcessFactor)
set_tests_properties(time_scale_refuses_a_bad_value PROPERTIES
  ENVIRONMENT "MODALFOLD_TEST_TIME_SCALE=soon"
  PASS_REGULAR_EXPRESSION "MODALFOLD_TEST_TIME_SCALE='soon' is not a number\n"
  FAIL_REGULAR_EXPRESSION "PASSED|FAILED"
  TIMEOUT 60)

modalfold_add_test(server_test
  SOURCES
    admission_test.cpp
    auth_before_body_test.cpp
    auth_test.cpp
    convert_test.cpp
    daemon_process.cpp
    health_port_guard_test.cpp
    health_port_memory_test.cpp
    http2_request_meter_test.cpp
    main_port_limits_test.cpp
    memory_estimate_test.cpp
    request_plans_test.cpp
    server_options_test.cpp
    service_admission_test.cpp
    service_flow_test.cpp
    service_persistence_test.cpp
    service_security_test.cpp
    service_tenants_test.cpp
    service_validation_test.cpp
    session_store_test.cpp
    status_mapping_test.cpp
    test_server.cpp
    test_support.cpp
  LIBS modalfold_server modalfold_health_proto)
if(NOT MODALFOLD_OPENSSL)
  set(MODALFOLD_OPENSSL "")  # the TLS test skips itself
endif()
target_compile_definitions(server_test PRIVATE
  MODALFOLD_OPENSSL="${MODALFOLD_OPENSSL}"
  MODALFOLDD_PATH="$<TARGET_FILE:modalfoldd>")
add_dependencies(server_test modalfoldd)


# server_fault_test: modalfoldd as a child process under faults — kill -9 at seeded moments
# under load, a full disk (file-size limit) and a read-only data dir (a bind mount in a private
# mount namespace, or chattr +i). Bounded in count and time (well under a minute).
modalfold_add_test(server_fault_test
  SOURCES
    daemon_process.cpp
    kill_under_load_test.cpp
    restart_memory_test.cpp
    storage_faults_test.cpp
    test_server.cpp
    test_support.cpp
  LIBS modalfold_server modalfold_doc_section)
target_compile_definitions(server_fault_test PRIVATE MODALFOLDD_PATH="$<TARGET_FILE:modalfoldd>")
add_dependencies(server_fault_test modalfoldd)
