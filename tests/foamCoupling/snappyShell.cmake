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

# A half case (mirrorY yes) holds only states symmetric in y: a twist term odd in y
# that is not zero is an error naming it; the same kinematics with the twist at zero
# meshes (the check is on the state, not on the kinematics).
add_test(NAME foamCoupling.snappyShell.copyTwist
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${snappy_source} -DTARGET=${snappy_work}/twist
          -P ${CMAKE_CURRENT_SOURCE_DIR}/snappyShell/twistCase.cmake)
set_tests_properties(foamCoupling.snappyShell.copyTwist PROPERTIES
  FIXTURES_SETUP snappyShellTwistCase)
snapfoam_foam_test(snappyShell.asymmetricStateOnHalfCase failure
  "FOAM FATAL ERROR.*State option -q: coordinate t = 0.5 \\(term x\\^2 y\\^1, odd in y\\) makes the shell asymmetric.*mirrorY yes"
  $<TARGET_FILE:shellSurface> -case ${snappy_work}/twist -q "(10 -20 -10 0.5)")
snapfoam_foam_test(snappyShell.symmetricStateOnHalfCase success
  "State q \\(option -q\\): q1 = 10 q3 = -20 q4 = -10 t = 0"
  $<TARGET_FILE:shellSurface> -case ${snappy_work}/twist -q "(10 -20 -10 0)")
set_tests_properties(foamCoupling.snappyShell.asymmetricStateOnHalfCase
  foamCoupling.snappyShell.symmetricStateOnHalfCase PROPERTIES
  FIXTURES_REQUIRED snappyShellTwistCase)
