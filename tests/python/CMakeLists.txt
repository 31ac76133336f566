# The Python client (client/python, built into ${MODALFOLD_PYTHON_DIR}) against modalfoldd on
# loopback: one CTest test per unittest module, run by Debian's interpreter, which has
# python3-grpcio, python3-protobuf and python3-numpy (a pyenv or venv python3 may lack them).
if(NOT TARGET modalfold_python OR NOT TARGET modalfoldd OR NOT TARGET modalfold)
  return()
endif()
find_program(MODALFOLD_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(MODALFOLD_PYTHON3 NAMES python3 REQUIRED)

set(_environment
  "PYTHONPATH=${MODALFOLD_PYTHON_DIR}:${CMAKE_CURRENT_SOURCE_DIR}"
  PYTHONDONTWRITEBYTECODE=1
  "MODALFOLDD=$<TARGET_FILE:modalfoldd>"
  "MODALFOLD_CLI=$<TARGET_FILE:modalfold>"
  "MODALFOLD_EXAMPLES=${PROJECT_SOURCE_DIR}/examples"
  "MODALFOLD_FOLD_MODE_EXAMPLE=${PROJECT_SOURCE_DIR}/examples/python/fold_mode.py")

foreach(module sessions modes streams errors fold_mode_example)
  add_test(NAME python_${module}
           COMMAND ${MODALFOLD_PYTHON3} -m unittest -v test_${module}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  # Seconds each on an idle machine; the margin is for a loaded one.
  set_tests_properties(python_${module} PROPERTIES LABELS python TIMEOUT 300
                       ENVIRONMENT "${_environment}")
endforeach()
