# apps/shellScaleFields (the start fields rescaled from one freestream velocity to
# another) and the driver's use of it, on a block mesh of tests/foamCoupling/loopCase
# (tests/foamCoupling/scaleFieldsTest.py says what it compares; a few seconds).
# Included from tests/foamCoupling/CMakeLists.txt after velocityLoop.cmake (its tools
# fixture: a missing tool fails velocityLoop.tools).
# SPDX-License-Identifier: GPL-3.0-or-later
add_test(NAME foamCoupling.scaleFields
  COMMAND ${SNAPFOAM_LOOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/scaleFieldsTest.py
          --work ${CMAKE_CURRENT_BINARY_DIR}/scaleFields
          --apps $<TARGET_FILE_DIR:shellScaleFields>
          --lib $<TARGET_FILE_DIR:snapfoamFoamCoupling>)
set_tests_properties(foamCoupling.scaleFields PROPERTIES
  ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT};PWD=${CMAKE_CURRENT_BINARY_DIR}"
  TIMEOUT 120
  FIXTURES_REQUIRED velocityLoopTools)
