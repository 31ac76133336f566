# gRPC and protoc, looked up once for the whole build (included by the top-level
# CMakeLists.txt when the service is built).
#
# Defines the imported targets modalfold::grpcpp and modalfold::grpcpp_reflection, the
# variables MODALFOLD_GRPC_PLUGIN (grpc_cpp_plugin) and MODALFOLD_GRPCPP_TARGET (gRPC's own
# target, for libraries that are installed: an exported link interface must name a target
# the package's users have, which modalfold::grpcpp is not), and the function
# modalfold_add_proto_library(). gRPC's CMake package is preferred; distributions without
# it get pkg-config's grpc++ and the plain reflection library.
include_guard(GLOBAL)

find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG QUIET)
add_library(modalfold::grpcpp INTERFACE IMPORTED GLOBAL)
add_library(modalfold::grpcpp_reflection INTERFACE IMPORTED GLOBAL)
if(gRPC_FOUND)
  target_link_libraries(modalfold::grpcpp INTERFACE gRPC::grpc++)
  target_link_libraries(modalfold::grpcpp_reflection INTERFACE gRPC::grpc++_reflection)
  set(MODALFOLD_GRPC_PLUGIN $<TARGET_FILE:gRPC::grpc_cpp_plugin>)
  set(MODALFOLD_GRPCPP_TARGET gRPC::grpc++)
else()
  pkg_check_modules(GRPCPP REQUIRED IMPORTED_TARGET GLOBAL grpc++)
  find_library(GRPCPP_REFLECTION_LIBRARY grpc++_reflection REQUIRED)
  find_program(MODALFOLD_GRPC_PLUGIN grpc_cpp_plugin REQUIRED)
  target_link_libraries(modalfold::grpcpp INTERFACE PkgConfig::GRPCPP)
  set(MODALFOLD_GRPCPP_TARGET PkgConfig::GRPCPP)
  target_link_libraries(modalfold::grpcpp_reflection INTERFACE ${GRPCPP_REFLECTION_LIBRARY})
endif()

# modalfold_add_proto_library(NAME ROOT dir OUT dir [INSTALL_INCLUDE dir] [MESSAGES file...]
#                             [SERVICES file...]):
# a static library of the C++ that protoc generates at build time from the .proto files
# (paths relative to ROOT) into OUT: messages for every file, and gRPC stubs too for SERVICES.
# Include the headers as "<path relative to ROOT>.pb.h"; INSTALL_INCLUDE is where an installed
# copy finds them. Sets NAME_HEADERS (the generated headers) and NAME_PROTO_FILES (the .proto
# files) in the caller's scope, for install rules.
function(modalfold_add_proto_library name)
  cmake_parse_arguments(ARG "" "ROOT;OUT;INSTALL_INCLUDE" "MESSAGES;SERVICES" ${ARGN})
  file(MAKE_DIRECTORY ${ARG_OUT})
  set(sources)
  set(headers)
  set(proto_files)
  foreach(proto IN LISTS ARG_MESSAGES ARG_SERVICES)
    get_filename_component(dir ${proto} DIRECTORY)
    get_filename_component(stem ${proto} NAME_WE)
    set(base ${ARG_OUT}/${dir}/${stem})
    set(outputs ${base}.pb.cc ${base}.pb.h)
    set(args --proto_path=${ARG_ROOT} --cpp_out=${ARG_OUT})
    if(proto IN_LIST ARG_SERVICES)
      list(APPEND outputs ${base}.grpc.pb.cc ${base}.grpc.pb.h)
      list(APPEND args --grpc_out=${ARG_OUT} --plugin=protoc-gen-grpc=${MODALFOLD_GRPC_PLUGIN})
    endif()
    add_custom_command(
      OUTPUT ${outputs}
      COMMAND protobuf::protoc ${args} ${ARG_ROOT}/${proto}
      DEPENDS ${ARG_ROOT}/${proto} protobuf::protoc
      COMMENT "protoc ${proto}"
      VERBATIM)
    list(APPEND sources ${outputs})
    list(FILTER outputs INCLUDE REGEX "\\.h$")
    list(APPEND headers ${outputs})
    list(APPEND proto_files ${ARG_ROOT}/${proto})
  endforeach()
  add_library(${name} STATIC ${sources})
  # protoc gives every generated file the same internal names (schemas, ...): one per TU.
  set_target_properties(${name} PROPERTIES UNITY_BUILD OFF)
  target_include_directories(${name} SYSTEM PUBLIC $<BUILD_INTERFACE:${ARG_OUT}>)
  if(ARG_INSTALL_INCLUDE)
    target_include_directories(${name} SYSTEM PUBLIC $<INSTALL_INTERFACE:${ARG_INSTALL_INCLUDE}>)
  endif()
  target_link_libraries(${name} PUBLIC protobuf::libprotobuf ${MODALFOLD_GRPCPP_TARGET})
  set(${name}_HEADERS ${headers} PARENT_SCOPE)
  set(${name}_PROTO_FILES ${proto_files} PARENT_SCOPE)
endfunction()
