# modalfold_core: pure numerics (Eigen, CHOLMOD, Spectra; fmt for messages). No Protobuf, gRPC or
# logging library here: the service and the CLI log, core returns what happened.
# modalfold_common: Status and StatusOr, the escaping of wire text and the writing of sizes for
# messages and logs, for code that reports errors without numerics (the server's runtime:
# worker pool, job runner, durable files).
add_library(modalfold_common STATIC common/byte_size.cpp common/log_escape.cpp common/status.cpp)
target_include_directories(modalfold_common PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/modalfold>)
# Installed with the client library (cmake/install.cmake): the warning policy is build-only.
target_link_libraries(modalfold_common PRIVATE $<BUILD_INTERFACE:modalfold_warnings>)

add_library(modalfold_core STATIC)
target_include_directories(modalfold_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(modalfold_core
  PUBLIC modalfold::cholmod modalfold::spectra modalfold_common Eigen3::Eigen fmt::fmt OpenMP::OpenMP_CXX
  PRIVATE modalfold_warnings PkgConfig::OPENBLAS)
# A computation's `threads` option is its thread count: Eigen's dense products would otherwise
# run on OpenMP's default team (every core) whatever a job asked for (a 40x40 sheet's 100
# modes at threads = 1 spent 15 % more CPU on a second thread). PUBLIC, so that every target
# instantiating Eigen beside the core compiles its templates the same way.
target_compile_definitions(modalfold_core PUBLIC EIGEN_DONT_PARALLELIZE)

# Each concept folder lists its own sources (explicit lists, no GLOB); all must be there.
foreach(concept mesh material energy model solve modes folding contact design)
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${concept}/CMakeLists.txt)
    message(FATAL_ERROR "core/${concept}/CMakeLists.txt is missing")
  endif()
  add_subdirectory(${concept})
endforeach()
