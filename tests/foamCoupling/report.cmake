# The report (scripts/paperFigures.py -> postProcessing/report/index.html), rendered in
# headless Chromium: every <img> must have loaded, a screenshot is taken. The checks are
# the subcommands of reportTest.py, each in its own folder under
# <build>/tests/foamCoupling/report/. Included from tests/foamCoupling/CMakeLists.txt after
# velocityLoop.cmake (SNAPFOAM_LOOP_PYTHON, SNAPFOAM_FOAM_TEST_ENVIRONMENT, its tools fixture).
# SPDX-License-Identifier: GPL-3.0-or-later
#
#   report.tools         chromium is installed (./Allwmake installs it): a missing one FAILS
#   report.geometry      the report's S(x, y) from q against shellSurface's VTK (2 and 3 coordinates)
#   report.snap          synthetic snapping record on snapCase's shell: 5 figures, all loaded
#   report.tracedTipLoad traced-path tip-load study (imperfect clamp): two states per 3-D panel
#   report.noSnap        the real loop on loopCase with the yPlane sample: flow figure from it
#   report.missingImage  a deleted figure must be detected as not loaded (the negative check)

function(report_test check timeout)
  add_test(NAME foamCoupling.report.${check}
    COMMAND ${SNAPFOAM_LOOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reportTest.py ${check}
            --work ${CMAKE_CURRENT_BINARY_DIR}/report
            --apps $<TARGET_FILE_DIR:shellStep>
            --lib $<TARGET_FILE_DIR:snapfoamFoamCoupling>)
  set_tests_properties(foamCoupling.report.${check} PROPERTIES
    ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT};PWD=${CMAKE_CURRENT_BINARY_DIR}"
    TIMEOUT ${timeout})
  if(ARGN)
    set_tests_properties(foamCoupling.report.${check} PROPERTIES FIXTURES_REQUIRED "${ARGN}")
  endif()
endfunction()

report_test(tools 60)
set_tests_properties(foamCoupling.report.tools PROPERTIES FIXTURES_SETUP reportTools)
report_test(geometry 60 velocityLoopTools)
report_test(snap 180 "reportTools;velocityLoopTools")
report_test(tracedTipLoad 120 "reportTools;velocityLoopTools")
report_test(noSnap 300 "reportTools;velocityLoopTools")
report_test(missingImage 180 "reportTools;velocityLoopTools")
