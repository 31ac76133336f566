cmake_minimum_required(VERSION 3.25)
project(modalfold VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MODALFOLD_WERROR "Treat warnings as errors (on in CI)" OFF)
option(MODALFOLD_BUILD_TESTS "Build the test suite" ON)
option(MODALFOLD_BUILD_BENCHMARKS "Build the benchmark executables" ON)
option(MODALFOLD_BUILD_SERVICE "Build proto, server and client (needs gRPC)" ON)
option(MODALFOLD_TSAN "Build with ThreadSanitizer" OFF)
set(MODALFOLD_SANITIZE "" CACHE STRING
    "Sanitizers for every first-party target, e.g. address,undefined (deploy/sanitize.sh)")
option(MODALFOLD_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; deploy/fuzz.sh)" OFF)

# One interface target carries the warning policy for every first-party target.
add_library(modalfold_warnings INTERFACE)
target_compile_options(modalfold_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
# GCC 12 reports -Wrestrict inside libstdc++'s std::string at -O2 (GCC bug 105329, a false
# positive in the library header, not in our code); it would fail -Werror builds spuriously.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(modalfold_warnings INTERFACE -Wno-restrict)
endif()
if(MODALFOLD_WERROR)
  target_compile_options(modalfold_warnings INTERFACE -Werror)
endif()
if(MODALFOLD_TSAN)
  # GCC 12's TSAN instrumentation makes -Wmaybe-uninitialized fire inside libstdc++ on an
  # empty std::optional<std::string> (server_options.cpp), a false positive that would fail
  # the -Werror build; the normal build keeps the warning.
  add_compile_options(-fsanitize=thread -g -Wno-maybe-uninitialized)
  add_link_options(-fsanitize=thread)
endif()

if(MODALFOLD_SANITIZE)
  # Frame pointers keep the reports' stacks whole at -O1; a UB report is fatal like a memory one.
  add_compile_options(-fsanitize=${MODALFOLD_SANITIZE} -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${MODALFOLD_SANITIZE})
endif()
if(MODALFOLD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MODALFOLD_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Coverage for the fuzzer in every library; only the fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OPENBLAS REQUIRED IMPORTED_TARGET openblas)

# CHOLMOD and Spectra ship no CMake package on Debian: imported targets of our own, so that
# every user links a target rather than a path.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(modalfold::cholmod UNKNOWN IMPORTED)
set_target_properties(modalfold::cholmod PROPERTIES
  IMPORTED_LOCATION ${CHOLMOD_LIBRARY}
  INTERFACE_INCLUDE_DIRECTORIES ${CHOLMOD_INCLUDE_DIR}
  INTERFACE_LINK_LIBRARIES "${SUITESPARSECONFIG_LIBRARY};$<LINK_ONLY:PkgConfig::OPENBLAS>")
find_path(SPECTRA_INCLUDE_DIR Spectra/SymEigsShiftSolver.h REQUIRED)
add_library(modalfold::spectra INTERFACE IMPORTED)
set_target_properties(modalfold::spectra PROPERTIES
  INTERFACE_INCLUDE_DIRECTORIES ${SPECTRA_INCLUDE_DIR}
  INTERFACE_LINK_LIBRARIES Eigen3::Eigen)

add_subdirectory(core)
add_subdirectory(client/export)
if(MODALFOLD_BUILD_SERVICE)
  include(cmake/modalfold_grpc.cmake)
  add_subdirectory(proto)
  add_subdirectory(scene)
  add_subdirectory(server)
  add_subdirectory(client)
  include(cmake/install.cmake)
  include(cmake/package.cmake)
  option(MODALFOLD_BUILD_PYTHON "Build the Python client package (needs grpc_python_plugin)" ON)
  if(MODALFOLD_BUILD_PYTHON)
    add_subdirectory(client/python)
  endif()
  # The generated sections of docs/reliability.md (bench/soak, and the fault tests in
  # tests/server): text between named markers, the rest of the document kept. Defined here
  # because both the tests and the benchmarks use it, each may be built without the other.
  add_library(modalfold_doc_section STATIC bench/doc_section.cpp)
  target_link_libraries(modalfold_doc_section PUBLIC modalfold_common
                                              PRIVATE modalfold_server_runtime modalfold_warnings)
endif()

if(MODALFOLD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MODALFOLD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(MODALFOLD_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
