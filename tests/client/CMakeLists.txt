# Client-side tests. export_test covers client/export (builds without gRPC).
if(TARGET modalfold_export)
  find_package(nlohmann_json 3.10 REQUIRED)
  modalfold_add_test(export_test
    SOURCES
      export_fold_test.cpp
      export_gltf_test.cpp
      export_gltf_inspect_test.cpp
      export_plot_test.cpp
      export_render_test.cpp
      export_report_test.cpp
      export_svg_test.cpp
    LIBS modalfold_export nlohmann_json::nlohmann_json)
endif()

# client_test: the client library against the embedded server and a modalfoldd child process.
# cli_test: the modalfold binary end to end. Both run the built executables by path.
if(TARGET modalfold_client AND TARGET modalfold AND TARGET modalfoldd)
  find_package(nlohmann_json 3.10 REQUIRED)
  modalfold_add_test(client_test
    SOURCES client_test.cpp
    LIBS modalfold_client_core modalfold_embedded modalfold_server)
  target_compile_definitions(client_test PRIVATE MODALFOLDD_PATH="$<TARGET_FILE:modalfoldd>")
  add_dependencies(client_test modalfoldd)

  modalfold_add_test(cli_test
    SOURCES cli_test.cpp cli_tile_test.cpp cli_support_test.cpp
    LIBS modalfold_export nlohmann_json::nlohmann_json)
  target_compile_definitions(cli_test PRIVATE
    MODALFOLD_CLI_PATH="$<TARGET_FILE:modalfold>"
    MODALFOLDD_PATH="$<TARGET_FILE:modalfoldd>")
  add_dependencies(cli_test modalfold modalfoldd)

  # client_hostile_server_test: the library and the CLI against a fake server that lies,
  # pages forever, stalls or cuts streams short.
  modalfold_add_test(client_hostile_server_test
    SOURCES hostile_server_test.cpp
    LIBS modalfold_client)
  target_compile_definitions(client_hostile_server_test PRIVATE MODALFOLD_CLI_PATH="$<TARGET_FILE:modalfold>")
  add_dependencies(client_hostile_server_test modalfold)
endif()
