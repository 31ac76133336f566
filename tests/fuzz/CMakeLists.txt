# libFuzzer targets (MODALFOLD_FUZZ=ON, clang): one per reader of outside bytes, each
# fuzz_<name> with its seeds in corpus/<name>/. deploy/fuzz.sh builds `fuzz_targets` and
# runs them.
add_custom_target(fuzz_targets)

function(modalfold_add_fuzzer name)
  add_executable(fuzz_${name} ${name}_fuzz.cpp)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  # spdlog for fuzz_support.h, which quiets the service's logger in every target.
  target_link_libraries(fuzz_${name} PRIVATE modalfold_warnings spdlog::spdlog ${ARGN})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_targets fuzz_${name})
endfunction()

modalfold_add_fuzzer(obj_reader modalfold_core)
modalfold_add_fuzzer(ply_reader modalfold_core)
modalfold_add_fuzzer(scene_json modalfold_scene)
modalfold_add_fuzzer(wire_requests modalfold_server)
modalfold_add_fuzzer(session_file modalfold_server)
modalfold_add_fuzzer(job_file modalfold_server)
modalfold_add_fuzzer(glb_inspect modalfold_export)
modalfold_add_fuzzer(client_wire modalfold_client_core)
modalfold_add_fuzzer(http2_request_meter modalfold_server)
