# modalfold_python: the Python package `modalfold` assembled in the build tree
# (${MODALFOLD_PYTHON_DIR}, put it on PYTHONPATH): the sources of client/python/modalfold
# copied, and the modalfold.v1 messages and stubs generated from proto/ by Debian's protoc and
# grpc_python_plugin (never committed).
find_package(Protobuf REQUIRED)
find_program(MODALFOLD_GRPC_PYTHON_PLUGIN grpc_python_plugin REQUIRED)

set(MODALFOLD_PYTHON_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "PYTHONPATH of the modalfold package")
set(_package ${MODALFOLD_PYTHON_DIR}/modalfold)
set(_proto_root ${PROJECT_SOURCE_DIR}/proto)
set(_protos modalfold/v1/scene.proto modalfold/v1/service.proto)

set(_generated ${_package}/v1/__init__.py
               ${_package}/v1/scene_pb2.py ${_package}/v1/service_pb2.py ${_package}/v1/service_pb2_grpc.py)
list(TRANSFORM _protos PREPEND ${_proto_root}/ OUTPUT_VARIABLE _proto_files)
add_custom_command(
  OUTPUT ${_generated}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_package}/v1
  COMMAND protobuf::protoc --proto_path=${_proto_root} --python_out=${MODALFOLD_PYTHON_DIR} ${_protos}
  COMMAND protobuf::protoc --proto_path=${_proto_root} --grpc_out=${MODALFOLD_PYTHON_DIR}
          --plugin=protoc-gen-grpc=${MODALFOLD_GRPC_PYTHON_PLUGIN} modalfold/v1/service.proto
  COMMAND ${CMAKE_COMMAND} -E touch ${_package}/v1/__init__.py
  DEPENDS ${_proto_files} protobuf::protoc
  COMMENT "protoc --python_out: modalfold.v1"
  VERBATIM)

set(_sources __init__.py arrays.py client.py errors.py results.py scenes.py)
list(TRANSFORM _sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/modalfold/)
set(_copies)
foreach(source IN LISTS _sources)
  get_filename_component(name ${source} NAME)
  add_custom_command(
    OUTPUT ${_package}/${name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${source} ${_package}/${name}
    DEPENDS ${source}
    VERBATIM)
  list(APPEND _copies ${_package}/${name})
endforeach()

add_custom_target(modalfold_python ALL DEPENDS ${_generated} ${_copies})
