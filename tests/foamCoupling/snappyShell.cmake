# snappyShell: shellSurface + blockMesh + snappyHexMesh on the unloaded shell in a small
# box (a few thousand cells, about 1 s); checkMesh must pass and the baffle patches shell
# and shell_slave must be walls with faces (tests/foamCoupling/snappyShell/run.sh).
# Plus shellSurface's refusals: a self-intersecting state, a -q of the wrong size, and
# -halfY against mirrorY no (the surface settings have one source, shellProperties).
# Included from tests/foamCoupling/CMakeLists.txt (uses snapfoam_foam_test and
# snapfoam_require_tools from there).
# SPDX-License-Identifier: GPL-3.0-or-later

# A missing tool is a failed test (foamCoupling.snappyShell.tools), not a dropped one.
snapfoam_require_tools(snappyShell snappyShellTools blockMesh snappyHexMesh checkMesh)
set_tests_properties(foamCoupling.snappyShell.tools PROPERTIES
  ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT}")

set(snappy_source ${CMAKE_CURRENT_SOURCE_DIR}/snappyShell/case)
set(snappy_work ${CMAKE_CURRENT_BINARY_DIR}/snappyShell)
add_test(NAME foamCoupling.snappyShell.mesh
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/snappyShell/run.sh
          $<TARGET_FILE:shellSurface> ${snappy_source} ${snappy_work}/mesh)
set_tests_properties(foamCoupling.snappyShell.mesh PROPERTIES
  ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT}"
  FIXTURES_REQUIRED snappyShellTools
  PASS_REGULAR_EXPRESSION "snappyShell: OK"
  FAIL_REGULAR_EXPRESSION "snappyShell: FAILED"
  TIMEOUT 120)

# shellSurface reads the source case and writes constant/triSurface: use a copy.
add_test(NAME foamCoupling.snappyShell.copy
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${snappy_source} ${snappy_work}/errors)
set_tests_properties(foamCoupling.snappyShell.copy PROPERTIES
  FIXTURES_SETUP snappyShellCase)
# q1 = 60 /m curls the sheet by about 20 rad: it must wind through itself.
snapfoam_foam_test(snappyShell.selfIntersection failure
  "FOAM FATAL ERROR.*not valid: the surface self-intersects"
  $<TARGET_FILE:shellSurface> -case ${snappy_work}/errors -q "(60 0 0)")
snapfoam_foam_test(snappyShell.stateSize failure
  "FOAM FATAL ERROR.*Option -q has 2 values, the kinematics has 3 coordinates"
  $<TARGET_FILE:shellSurface> -case ${snappy_work}/errors -q "(1 2)")
set_tests_properties(foamCoupling.snappyShell.selfIntersection
  foamCoupling.snappyShell.stateSize PROPERTIES FIXTURES_REQUIRED snappyShellCase)

# -halfY cannot contradict the surface dictionary: mirrorY no + -halfY is an error
add_test(NAME foamCoupling.snappyShell.copyWhole
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${snappy_source} -DTARGET=${snappy_work}/whole
          -P ${CMAKE_CURRENT_SOURCE_DIR}/snappyShell/wholeCase.cmake)
set_tests_properties(foamCoupling.snappyShell.copyWhole PROPERTIES
  FIXTURES_SETUP snappyShellWholeCase)
snapfoam_foam_test(snappyShell.halfYContradiction failure
  "FOAM FATAL ERROR.*Option -halfY contradicts entry 'mirrorY' no in the surface sub-dictionary of .*whole/constant/shellProperties"
  $<TARGET_FILE:shellSurface> -case ${snappy_work}/whole -unloaded -halfY)
set_tests_properties(foamCoupling.snappyShell.halfYContradiction PROPERTIES
  FIXTURES_REQUIRED snappyShellWholeCase)
