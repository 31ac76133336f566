# The installed package (issue #28): check_install.py installs this build into a temporary
# prefix and builds tests/install/consumer against it, then runs it against the installed
# modalfoldd on loopback; and it makes the .debs with cpack and reads them with dpkg-deb.
# Both use the whole build's install rules, so they exist only in the service build.
if(NOT (TARGET modalfold_client AND TARGET modalfold AND TARGET modalfoldd))
  return()
endif()

# The Debian interpreter, as tests/deploy does (a pyenv python3 may come first on PATH).
find_program(MODALFOLD_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(MODALFOLD_PYTHON3 NAMES python3 REQUIRED)

set(check_install ${CMAKE_CURRENT_SOURCE_DIR}/check_install.py)
set(consumer_flags --consumer ${CMAKE_CURRENT_SOURCE_DIR}/consumer --cxx-compiler ${CMAKE_CXX_COMPILER})
if(CMAKE_CXX_COMPILER_LAUNCHER)
  list(APPEND consumer_flags --launcher ${CMAKE_CXX_COMPILER_LAUNCHER})
endif()
add_test(NAME install_consumer
         COMMAND ${MODALFOLD_PYTHON3} ${check_install} install --build-dir ${CMAKE_BINARY_DIR}
                 ${consumer_flags})
add_test(NAME install_deb
         COMMAND ${MODALFOLD_PYTHON3} ${check_install} deb --build-dir ${CMAKE_BINARY_DIR})
set_tests_properties(install_consumer install_deb PROPERTIES LABELS install TIMEOUT 600)
# The consumer's compile loads both cores: alone, so that it skews no timed test beside it.
set_tests_properties(install_consumer PROPERTIES RUN_SERIAL TRUE)
