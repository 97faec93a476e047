# The hard flow cases of issue 11 (tests/foamCoupling/flowHardCasesTest.py says what each
# requires): cases/aileron's flow set-up on a mesh level coarser than coarse (about 10k
# cells, seconds a solve).
#   flowHardCases.speeds  the unloaded 129-degree curl at 1, 20 and 50 m/s: converged on the
#                         first attempt, drag, lift and generalised forces as U^2 within 2%
#   flowHardCases.flat    the flat shell along the flow at 25 m/s: pressure drag and lift
#                         coefficients near zero; the unsettled window rule recorded
# Included from tests/foamCoupling/CMakeLists.txt after velocityLoop.cmake (its python and
# its tools fixture: a missing tool fails velocityLoop.tools).
# SPDX-License-Identifier: GPL-3.0-or-later
foreach(check speeds flat)
  add_test(NAME foamCoupling.flowHardCases.${check}
    COMMAND ${SNAPFOAM_LOOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/flowHardCasesTest.py ${check}
            --work ${CMAKE_CURRENT_BINARY_DIR}/flowHardCases
            --apps $<TARGET_FILE_DIR:shellStep>
            --lib $<TARGET_FILE_DIR:snapfoamFoamCoupling>)
  set_tests_properties(foamCoupling.flowHardCases.${check} PROPERTIES
    ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT};PWD=${CMAKE_CURRENT_BINARY_DIR}"
    TIMEOUT 180
    FIXTURES_REQUIRED velocityLoopTools)
endforeach()
