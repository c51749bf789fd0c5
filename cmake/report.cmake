# The HTML report (`cellsched report`, docs/model.md §8 "Report"): the page's template, CSS and
# JavaScript (src/report/) and three.js with its OrbitControls (Debian's libjs-three, which
# scripts/setup.sh installs) are embedded into the cellsched binary at build time as string
# constants (cmake/embed_files.cmake), so the installed program needs none of them at run time.
find_file(CELLSCHED_THREE_JS three.min.js PATHS /usr/share/javascript/three NO_DEFAULT_PATH
          DOC "three.js (Debian's libjs-three), inlined into the HTML report")
find_file(CELLSCHED_THREE_ORBIT OrbitControls.js
          PATHS /usr/share/javascript/three/examples/js/controls NO_DEFAULT_PATH
          DOC "three.js OrbitControls (non-module build, Debian's libjs-three)")
if(NOT CELLSCHED_THREE_JS OR NOT CELLSCHED_THREE_ORBIT)
  message(FATAL_ERROR "three.js not found: the HTML report inlines Debian's libjs-three "
                      "(/usr/share/javascript/three/three.min.js and "
                      "examples/js/controls/OrbitControls.js). Install it with scripts/setup.sh "
                      "or `apt-get install libjs-three`, or point CELLSCHED_THREE_JS and "
                      "CELLSCHED_THREE_ORBIT at those two files.")
endif()

set(report_dir ${PROJECT_SOURCE_DIR}/src/report)
# The page's own scripts, concatenated in this order (each a file under 600 lines).
set(CELLSCHED_REPORT_JS ${report_dir}/fk.js ${report_dir}/scene.js ${report_dir}/gantt.js
                        ${report_dir}/charts.js ${report_dir}/main.js)
string(REPLACE ";" "|" report_js_joined "${CELLSCHED_REPORT_JS}")
set(report_names kReportTemplate kReportCss kReportJs kThreeJs kThreeOrbitControls)
set(report_entries ${report_dir}/template.html ${report_dir}/report.css ${report_js_joined}
                   ${CELLSCHED_THREE_JS} ${CELLSCHED_THREE_ORBIT})
set(report_files ${report_dir}/template.html ${report_dir}/report.css ${CELLSCHED_REPORT_JS}
                 ${CELLSCHED_THREE_JS} ${CELLSCHED_THREE_ORBIT})
set(report_header ${CMAKE_BINARY_DIR}/generated/report_assets.hpp)
string(REPLACE ";" "," report_names_arg "${report_names}")
string(REPLACE ";" "," report_files_arg "${report_entries}")
add_custom_command(
  OUTPUT ${report_header}
  COMMAND ${CMAKE_COMMAND} -DOUT=${report_header} -DNAMES=${report_names_arg}
          -DFILES=${report_files_arg} -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${report_files} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the HTML report's files" VERBATIM)
target_sources(cellsched_cli PRIVATE ${report_header})
target_include_directories(cellsched_cli PRIVATE ${CMAKE_BINARY_DIR}/generated)

# Tests of the page in Node.js and a real browser (tests/browser/): report_examples makes the
# example reports (a CTest fixture), report_fk checks the page's forward kinematics against the
# library's, report_browser opens every report in Debian's headless chromium with playwright-core
# (scripts/setup.sh installs chromium and runs `npm ci` in tests/browser) and saves a screenshot
# (CELLSCHED_UPDATE_SCREENSHOT=1 ctest -R report_browser: also docs/img/report.png). They share the example directory, hence the resource lock.
if(CELLSCHED_BUILD_TESTS)
  find_program(CELLSCHED_NODE NAMES node nodejs DOC "Node.js for the report tests")
  if(NOT CELLSCHED_NODE)
    message(WARNING "node not found: the report tests (tests/browser) will fail; "
                    "run scripts/setup.sh")
    set(CELLSCHED_NODE node)
  endif()
  set(browser_dir ${PROJECT_SOURCE_DIR}/tests/browser)
  set(examples_dir ${CMAKE_BINARY_DIR}/report_examples)
  add_test(NAME report_examples
           COMMAND ${CELLSCHED_NODE} ${browser_dir}/examples.mjs --cli $<TARGET_FILE:cellsched>
                   --source ${PROJECT_SOURCE_DIR} --work ${examples_dir})
  add_test(NAME report_fk
           COMMAND ${CELLSCHED_NODE} ${browser_dir}/fk_test.mjs --cli $<TARGET_FILE:cellsched>
                   --source ${PROJECT_SOURCE_DIR} --work ${examples_dir})
  add_test(NAME report_browser
           COMMAND ${CELLSCHED_NODE} ${browser_dir}/report_test.mjs --source ${PROJECT_SOURCE_DIR}
                   --work ${examples_dir} --screenshot ${examples_dir}/report.png
                   --docs-screenshot ${PROJECT_SOURCE_DIR}/docs/img/report.png)
  set_tests_properties(report_examples PROPERTIES FIXTURES_SETUP report_examples
                       RESOURCE_LOCK report_examples TIMEOUT 180)
  set_tests_properties(report_fk report_browser PROPERTIES FIXTURES_REQUIRED report_examples
                       RESOURCE_LOCK report_examples TIMEOUT 180)
endif()
