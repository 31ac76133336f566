add_executable(modalfold_bench core_bench.cpp)
target_link_libraries(modalfold_bench PRIVATE modalfold_core modalfold_warnings)
target_compile_definitions(modalfold_bench PRIVATE MODALFOLD_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

# Folds on a nonconvex path (issue #23): first steps off the flat sheet, the main job's
# snap-throughs, with --long the 40×40 fold of mode 6 to 90° (fold_bench.cpp).
add_executable(fold_bench fold_bench.cpp)
target_link_libraries(fold_bench PRIVATE modalfold_core modalfold_warnings)
target_compile_definitions(fold_bench PRIVATE MODALFOLD_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

# Scale (issue #23): factorization by threads, a Newton iteration ÷ its factorization
# (scale_bench.cpp).
add_executable(scale_bench scale_bench.cpp)
target_link_libraries(scale_bench PRIVATE modalfold_core modalfold_warnings)

# Inverse design: sphere fit on the 20×20 sheet (design_bench.cpp).
add_executable(design_bench design_bench.cpp)
target_link_libraries(design_bench PRIVATE modalfold_core modalfold_warnings)
target_compile_definitions(design_bench PRIVATE MODALFOLD_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")

# Self-contact cost: Newton iteration with and without contact, kAuto overhead (contact_bench.cpp).
add_executable(contact_bench contact_bench.cpp)
target_link_libraries(contact_bench PRIVATE modalfold_core modalfold_warnings)

# Periodic cell vs the 40×40 sheet it tiles: modes and a 10-step fold (periodic_bench.cpp).
add_executable(periodic_bench periodic_bench.cpp)
target_link_libraries(periodic_bench PRIVATE modalfold_core modalfold_warnings)

# Speed versus accuracy of the quality presets (issue #10): writes docs/tradeoff.md and .png.
# Needs the scene library (the presets), hence the service build; CI builds it, never runs it.
# The study is a library so that tests/bench can check the tool's parts without a run.
if(TARGET modalfold_scene)
  add_library(modalfold_tradeoff STATIC
    tradeoff/forked_run.cpp
    tradeoff/plate_theory.cpp
    tradeoff/report_files.cpp
    tradeoff/tradeoff_accuracy.cpp
    tradeoff/tradeoff_cases.cpp
    tradeoff/tradeoff_report.cpp
    tradeoff/tradeoff_study.cpp)
  target_link_libraries(modalfold_tradeoff PUBLIC modalfold_scene modalfold_export PRIVATE modalfold_warnings)
  add_executable(tradeoff_bench tradeoff_bench.cpp)
  target_link_libraries(tradeoff_bench PRIVATE modalfold_tradeoff modalfold_warnings)
endif()

# RPC overhead (issue #7): the same requests in core, through the embedded in-process server
# and over loopback TCP (rpc_bench.cpp). Needs the service build; CI builds it, never runs it.
if(TARGET modalfold_client)
  add_executable(rpc_bench rpc_bench.cpp)
  target_link_libraries(rpc_bench PRIVATE modalfold_client_core modalfold_embedded modalfold_server
                                          modalfold_warnings)
  target_compile_definitions(rpc_bench PRIVATE MODALFOLD_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
endif()


# Soak (issue #26): N clients for T seconds against a modalfoldd child process (soak.cpp);
# tests/bench runs a short --check version.
if(TARGET modalfold_server AND TARGET modalfoldd)
  add_executable(soak soak.cpp)
  target_link_libraries(soak PRIVATE modalfold_server modalfold_doc_section modalfold_warnings)
  target_compile_definitions(soak PRIVATE MODALFOLDD_PATH="$<TARGET_FILE:modalfoldd>")
  add_dependencies(soak modalfoldd)
endif()
