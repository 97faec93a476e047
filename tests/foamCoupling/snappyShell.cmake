# snappyShell: shellSurface + blockMesh + snappyHexMesh on the unloaded shell in a small
# box (a few thousand cells, about 1 s); checkMesh must pass and the baffle patches shell
# and shell_slave must be walls with faces (tests/foamCoupling/snappyShell/run.sh).
# Plus shellSurface's refusals: a self-intersecting state and a -q of the wrong size.
# Included from tests/foamCoupling/CMakeLists.txt (uses snapfoam_foam_test from there).
# SPDX-License-Identifier: GPL-3.0-or-later

find_program(SNAPFOAM_SNAPPYHEXMESH snappyHexMesh)
if(SNAPFOAM_BLOCKMESH AND SNAPFOAM_SNAPPYHEXMESH)
  set(snappy_source ${CMAKE_CURRENT_SOURCE_DIR}/snappyShell/case)
  set(snappy_work ${CMAKE_CURRENT_BINARY_DIR}/snappyShell)
  add_test(NAME foamCoupling.snappyShell.mesh
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/snappyShell/run.sh
            $<TARGET_FILE:shellSurface> ${snappy_source} ${snappy_work}/mesh)
  set_tests_properties(foamCoupling.snappyShell.mesh PROPERTIES
    ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT}"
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
endif()
