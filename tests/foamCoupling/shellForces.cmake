# The shellForces function object (src/foamCoupling/shellForces) on a small case: a curled
# 0.1 x 0.05 m shell baffle (snappyHexMesh) in a box, laminar simpleFoam, about 12k cells.
# Included from tests/foamCoupling/CMakeLists.txt (uses SNAPFOAM_FOAM_TEST_ENVIRONMENT and
# snapfoam_foam_test from there).
# SPDX-License-Identifier: GPL-3.0-or-later
#
#   shellForces.mesh               blockMesh + snappyHexMesh (fixture shellForcesMesh)
#   shellForces.serial             simpleFoam, stopped by shellForces on convergence
#   shellForces.check              (1) total force = built-in forces to 1e-8, (2) every face
#                                  mapped within tolerance, (3) result.json converged, finite,
#                                  F_q1 < 0 (the drag opens the curled shell)
#   shellForces.parallel(.check)   the same with decomposePar + mpirun -np 2
#   shellForces.serialVsParallel   (4) the two agree to the convergence tolerance
#   shellForces.mirror(.check)     mirrorY: the half y >= 0 (symmetry plane) gives the whole
#                                  shell's values (2 x forces; side 0; close to the whole case)
#   shellForces.missing.<key>      (5) a missing key is a FatalIOError naming it

find_program(SNAPFOAM_SIMPLEFOAM simpleFoam)
find_program(SNAPFOAM_SNAPPYHEXMESH snappyHexMesh)
find_program(SNAPFOAM_MPIRUN mpirun)
find_package(Python3 COMPONENTS Interpreter)
if(NOT SNAPFOAM_BLOCKMESH OR NOT SNAPFOAM_SIMPLEFOAM OR NOT SNAPFOAM_SNAPPYHEXMESH
   OR NOT Python3_Interpreter_FOUND)
  message(STATUS "shellForces tests: blockMesh, snappyHexMesh, simpleFoam or python3 missing")
  return()
endif()

set(SHELL_FORCES_CASE ${CMAKE_CURRENT_SOURCE_DIR}/shellForcesCase)
set(SHELL_FORCES_RUN ${SHELL_FORCES_CASE}/Allrun)
set(SHELL_FORCES_CHECK ${Python3_EXECUTABLE} ${SHELL_FORCES_CASE}/checkShellForces.py)
set(SHELL_FORCES_WORK ${CMAKE_CURRENT_BINARY_DIR}/shellForces)

function(shell_forces_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "SETUP;REQUIRED" "COMMAND")
  add_test(NAME foamCoupling.shellForces.${name} COMMAND ${arg_COMMAND})
  set_tests_properties(foamCoupling.shellForces.${name} PROPERTIES
    ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT};PWD=${CMAKE_CURRENT_BINARY_DIR}"
    TIMEOUT 180)
  if(arg_SETUP)
    set_tests_properties(foamCoupling.shellForces.${name} PROPERTIES FIXTURES_SETUP "${arg_SETUP}")
  endif()
  if(arg_REQUIRED)
    set_tests_properties(foamCoupling.shellForces.${name} PROPERTIES FIXTURES_REQUIRED "${arg_REQUIRED}")
  endif()
endfunction()

shell_forces_test(mesh SETUP shellForcesMesh
  COMMAND ${SHELL_FORCES_RUN} mesh ${SHELL_FORCES_WORK} $<TARGET_FILE:snapfoamFoamCoupling>)
shell_forces_test(serial REQUIRED shellForcesMesh SETUP shellForcesSerial
  COMMAND ${SHELL_FORCES_RUN} serial ${SHELL_FORCES_WORK})
shell_forces_test(check REQUIRED shellForcesSerial
  COMMAND ${SHELL_FORCES_CHECK} run ${SHELL_FORCES_WORK}/serial)

if(SNAPFOAM_MPIRUN)
  shell_forces_test(parallel REQUIRED shellForcesMesh SETUP shellForcesParallel
    COMMAND ${SHELL_FORCES_RUN} parallel ${SHELL_FORCES_WORK})
  shell_forces_test(parallel.check REQUIRED shellForcesParallel
    COMMAND ${SHELL_FORCES_CHECK} run ${SHELL_FORCES_WORK}/parallel)
  shell_forces_test(serialVsParallel REQUIRED "shellForcesSerial;shellForcesParallel"
    COMMAND ${SHELL_FORCES_CHECK} compare ${SHELL_FORCES_WORK}/serial ${SHELL_FORCES_WORK}/parallel)
  # Both simpleFoam runs need the two cores
  set_tests_properties(foamCoupling.shellForces.serial foamCoupling.shellForces.parallel
    PROPERTIES RESOURCE_LOCK shellForcesCores)
endif()

shell_forces_test(mirror SETUP shellForcesMirror
  COMMAND ${SHELL_FORCES_RUN} mirror ${SHELL_FORCES_WORK} $<TARGET_FILE:snapfoamFoamCoupling>)
shell_forces_test(mirror.check REQUIRED "shellForcesMirror;shellForcesSerial"
  COMMAND ${SHELL_FORCES_CHECK} mirror ${SHELL_FORCES_WORK}/mirror ${SHELL_FORCES_WORK}/serial)

# (5) A missing key stops the run with a FatalIOError naming it (not a skipped function object)
snapfoam_foam_test(shellForces.missing.patches failure
  "FOAM FATAL IO ERROR.*Entry 'patches' not found in dictionary.*shellForces"
  ${SHELL_FORCES_RUN} missing ${SHELL_FORCES_WORK} patches)
snapfoam_foam_test(shellForces.missing.distanceTolerance failure
  "FOAM FATAL IO ERROR.*Missing entry 'distanceTolerance'"
  ${SHELL_FORCES_RUN} missing ${SHELL_FORCES_WORK} distanceTolerance)
set_tests_properties(foamCoupling.shellForces.missing.patches
  foamCoupling.shellForces.missing.distanceTolerance PROPERTIES FIXTURES_REQUIRED shellForcesMesh)
