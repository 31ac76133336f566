find_package(GTest REQUIRED)
include(GoogleTest)

# Shared test support (finite-difference checker, fixtures' data paths).
add_library(modalfold_test_support INTERFACE)
target_include_directories(modalfold_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
target_compile_definitions(modalfold_test_support INTERFACE
  MODALFOLD_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
target_link_libraries(modalfold_test_support INTERFACE GTest::gtest GTest::gtest_main)

# modalfold_add_test(NAME [WITHOUT_CORE] SOURCES... [LIBS ...]): one gtest executable, its
# cases in CTest. WITHOUT_CORE: links only LIBS (tests that must build without the numerics).
function(modalfold_add_test name)
  cmake_parse_arguments(ARG "WITHOUT_CORE" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  if(NOT ARG_WITHOUT_CORE)
    target_link_libraries(${name} PRIVATE modalfold_core)
  endif()
  target_link_libraries(${name} PRIVATE modalfold_test_support modalfold_warnings ${ARG_LIBS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

# Test areas to build; narrow it while working on one part (-DMODALFOLD_TEST_AREAS=energy).
# Every area named must have a folder: a misspelt or removed one is an error, not a skip.
set(MODALFOLD_TEST_AREAS "mesh;energy;model;solve;modes;folding;contact;design;scene;server;client;python;browser;deploy;install;grpc;bench"
    CACHE STRING "Test folders under tests/ to build")
# Areas left out of that list: the sanitizer tree skips `install`, whose consumer project is
# built against the installed libraries with flags of its own (an uninstrumented link).
set(MODALFOLD_TEST_AREAS_SKIPPED "" CACHE STRING "Test folders left out of MODALFOLD_TEST_AREAS")
foreach(area ${MODALFOLD_TEST_AREAS_SKIPPED})
  list(REMOVE_ITEM MODALFOLD_TEST_AREAS ${area})
endforeach()
# Build trees configured before `material` left the list (it never had a folder: material
# tests are in model/) still hold it in their cache.
list(REMOVE_ITEM MODALFOLD_TEST_AREAS material)
foreach(area ${MODALFOLD_TEST_AREAS})
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    message(FATAL_ERROR "MODALFOLD_TEST_AREAS names '${area}', but tests/${area}/CMakeLists.txt does not exist")
  endif()
  add_subdirectory(${area})
endforeach()
