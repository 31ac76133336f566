# Deploy checks: plain CTest tests running tests/deploy/check_deploy.py (no gtest).
# They read deploy/, .ci/run and server/ids.h (the session
# metadata key); the last one also runs the
# daemon and the CLI, so it exists only when both targets are part of this build.

# The Debian interpreter first: deploy/install-deps.sh gives it python3-yaml, which a
# pyenv or venv python3 found earlier on PATH may lack.
find_program(MODALFOLD_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(MODALFOLD_PYTHON3 NAMES python3 REQUIRED)

set(check_deploy ${CMAKE_CURRENT_SOURCE_DIR}/check_deploy.py)
set(check_deploy_repo --repo ${PROJECT_SOURCE_DIR})

add_test(NAME deploy_dockerfile_matches_ci
         COMMAND ${MODALFOLD_PYTHON3} ${check_deploy} ${check_deploy_repo} dockerfile-matches-ci)
add_test(NAME deploy_manifests_parse
         COMMAND ${MODALFOLD_PYTHON3} ${check_deploy} ${check_deploy_repo} manifests)
add_test(NAME deploy_envoy_session_key
         COMMAND ${MODALFOLD_PYTHON3} ${check_deploy} ${check_deploy_repo} envoy-session-key)
# No manifest holds a literal secret; deploy/make-secrets.sh makes working ones.
add_test(NAME deploy_no_literal_secrets
         COMMAND ${MODALFOLD_PYTHON3} ${check_deploy} ${check_deploy_repo} secrets)
set_tests_properties(deploy_dockerfile_matches_ci deploy_manifests_parse deploy_envoy_session_key
                     deploy_no_literal_secrets
                     PROPERTIES LABELS deploy TIMEOUT 60)

# Every tracked C++ file matches .clang-format (deploy/format-check.sh --fix formats them).
add_test(NAME style_clang_format COMMAND bash ${PROJECT_SOURCE_DIR}/deploy/format-check.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(style_clang_format PROPERTIES LABELS style TIMEOUT 120)

# No production function (core, scene, server, client) is longer than 80 lines.
add_test(NAME style_function_length
         COMMAND ${MODALFOLD_PYTHON3} ${PROJECT_SOURCE_DIR}/deploy/function-length.py ${PROJECT_SOURCE_DIR})
set_tests_properties(style_function_length PROPERTIES LABELS style TIMEOUT 60)

# No two files of one target define the same internal name: the sanitizer tree is a unity
# build (deploy/sanitizer-build.sh), where such names collide.
add_test(NAME style_unity_names
         COMMAND ${MODALFOLD_PYTHON3} ${PROJECT_SOURCE_DIR}/deploy/unity-names.py --self-test ${PROJECT_SOURCE_DIR})
set_tests_properties(style_unity_names PROPERTIES LABELS style TIMEOUT 60)

# docs/architecture.md names every source file; nothing cites model notes outside the repo.
add_test(NAME style_architecture_map
         COMMAND ${MODALFOLD_PYTHON3} ${PROJECT_SOURCE_DIR}/deploy/architecture-check.py ${PROJECT_SOURCE_DIR})
set_tests_properties(style_architecture_map PROPERTIES LABELS style TIMEOUT 60)

if(TARGET modalfoldd AND TARGET modalfold)
  # Two daemon runs, each bounded: 10 s to SERVING, 15 s to exit after SIGTERM.
  add_test(NAME deploy_daemon_flags
           COMMAND ${MODALFOLD_PYTHON3} ${check_deploy} ${check_deploy_repo} daemon-flags
                   --daemon $<TARGET_FILE:modalfoldd> --cli $<TARGET_FILE:modalfold>)
  set_tests_properties(deploy_daemon_flags PROPERTIES LABELS deploy TIMEOUT 120)
endif()
