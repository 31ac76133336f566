# Generic gRPC clients (docs/grpc.md): reflection_client.py calls modalfoldd through server
# reflection only, with Debian's python3-grpcio and python3-protobuf and none of our
# generated code.
if(NOT TARGET modalfoldd)
  return()
endif()

# The Debian interpreter, as tests/deploy does (a pyenv python3 may come first on PATH).
find_program(MODALFOLD_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(MODALFOLD_PYTHON3 NAMES python3 REQUIRED)

add_test(NAME grpc_reflection_client
         COMMAND ${MODALFOLD_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/reflection_client.py
                 --daemon $<TARGET_FILE:modalfoldd>)
set_tests_properties(grpc_reflection_client PROPERTIES LABELS grpc TIMEOUT 120)
