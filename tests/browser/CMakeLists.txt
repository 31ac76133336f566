# The report in a real browser: report_in_chromium.py runs `modalfold run` on a small sheet and
# opens its report.html in headless Chromium (Debian's chromium, deploy/install-deps.sh).
# Screenshots of the page and of the viewer's first and last step stay in
# ${CMAKE_CURRENT_BINARY_DIR}/report_in_chromium.
if(NOT TARGET modalfold)
  return()
endif()
find_program(MODALFOLD_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(MODALFOLD_PYTHON3 NAMES python3 REQUIRED)
find_program(MODALFOLD_CHROMIUM NAMES chromium REQUIRED)

add_test(NAME report_in_chromium
         COMMAND ${MODALFOLD_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/report_in_chromium.py
                 --cli $<TARGET_FILE:modalfold> --chromium ${MODALFOLD_CHROMIUM}
                 --scene ${CMAKE_CURRENT_SOURCE_DIR}/small_sheet.json
                 --artefacts ${CMAKE_CURRENT_BINARY_DIR}/report_in_chromium)
# Measured 25 s at a load average of 20 on 2 cores, most of it Chromium starting its
# SwiftShader GPU process; the margin is for a loaded machine.
set_tests_properties(report_in_chromium PROPERTIES LABELS browser TIMEOUT 180)
