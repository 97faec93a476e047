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

#   shellForces.moved.<key>        (6) surfaceModel or mirrorY in the controlDict entry: a
#                                  FatalIOError saying it moved to shellProperties surface {}
#   shellForces.mismatch           (7) a shellState q other than the meshed one: the faces do
#                                  not map (FatalError naming the counts and tolerances)
#   shellForces.tolerated(.check)  (8) the same below maxUnmappedFraction 1: the run goes on,
#                                  the faces included (total = forces) and reported each line
#   shellForces.legendre(.check)   (9) 36 Legendre coordinates on the serial case's shape:
#                                  converged by the scaled test (ForceSettling, recomputed from
#                                  the .dat) where the per-force test is not; the serial forces
#   shellForces.tools              every tool the tests need is there ("<tool> not found")

# Debian's python3 (the checks use only the standard library)
set(SNAPFOAM_CHECK_PYTHON /usr/bin/python3)
snapfoam_require_tools(shellForces shellForcesTools
  blockMesh snappyHexMesh checkMesh simpleFoam decomposePar mpirun)
# The Allrun steps call the tools by name (PATH): the tools test checks the same PATH.
set_tests_properties(foamCoupling.shellForces.tools PROPERTIES
  ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT}")
if(NOT EXISTS ${SNAPFOAM_CHECK_PYTHON})
  # A test that fails, not a silently smaller suite
  add_test(NAME foamCoupling.shellForces.python
    COMMAND ${CMAKE_COMMAND} -DREQUIRE_TOOLS=shellForces
            -P ${CMAKE_CURRENT_SOURCE_DIR}/expectOutput.cmake -- python3=${SNAPFOAM_CHECK_PYTHON})
endif()

set(SHELL_FORCES_CASE ${CMAKE_CURRENT_SOURCE_DIR}/shellForcesCase)
set(SHELL_FORCES_RUN ${SHELL_FORCES_CASE}/Allrun)
set(SHELL_FORCES_CHECK ${SNAPFOAM_CHECK_PYTHON} ${SHELL_FORCES_CASE}/checkShellForces.py)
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

shell_forces_test(mesh SETUP shellForcesMesh REQUIRED shellForcesTools
  COMMAND ${SHELL_FORCES_RUN} mesh ${SHELL_FORCES_WORK} $<TARGET_FILE:snapfoamFoamCoupling>)
shell_forces_test(serial REQUIRED shellForcesMesh SETUP shellForcesSerial
  COMMAND ${SHELL_FORCES_RUN} serial ${SHELL_FORCES_WORK})
shell_forces_test(check REQUIRED shellForcesSerial
  COMMAND ${SHELL_FORCES_CHECK} run ${SHELL_FORCES_WORK}/serial)

shell_forces_test(parallel REQUIRED shellForcesMesh SETUP shellForcesParallel
  COMMAND ${SHELL_FORCES_RUN} parallel ${SHELL_FORCES_WORK})
shell_forces_test(parallel.check REQUIRED shellForcesParallel
  COMMAND ${SHELL_FORCES_CHECK} run ${SHELL_FORCES_WORK}/parallel)
shell_forces_test(serialVsParallel REQUIRED "shellForcesSerial;shellForcesParallel"
  COMMAND ${SHELL_FORCES_CHECK} compare ${SHELL_FORCES_WORK}/serial ${SHELL_FORCES_WORK}/parallel)
# Both simpleFoam runs need the two cores
set_tests_properties(foamCoupling.shellForces.serial foamCoupling.shellForces.parallel
  PROPERTIES RESOURCE_LOCK shellForcesCores)

shell_forces_test(mirror SETUP shellForcesMirror REQUIRED shellForcesTools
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

# (6) The surface settings have one source, constant/shellProperties surface {}
snapfoam_foam_test(shellForces.moved.mirrorY failure
  "FOAM FATAL IO ERROR.*Entry 'mirrorY' \\(value 'no'\\) in .*shellForces. is no longer read here: it moved to the shellProperties file's surface"
  ${SHELL_FORCES_RUN} add ${SHELL_FORCES_WORK} mirrorY no)
snapfoam_foam_test(shellForces.moved.surfaceModel failure
  "FOAM FATAL IO ERROR.*Entry 'surfaceModel' \\(value 'largeRotation'\\) in .*shellForces. is no longer read here: it moved to the shellProperties file's surface"
  ${SHELL_FORCES_RUN} add ${SHELL_FORCES_WORK} surfaceModel largeRotation)

# (7) The mesh is of q = (14 0 0), the state says (10 0 0): most faces are far from the
# surface the forces would be mapped onto
snapfoam_foam_test(shellForces.mismatch failure
  "FOAM FATAL ERROR.*shellForces shellForces: [0-9]+ of [0-9]+ faces of the patches .* do not map onto the shell surface: [0-9]+ farther than distanceTolerance 0\\.00125 m.*More than maxUnmappedFraction 0\\.001 of the faces"
  ${SHELL_FORCES_RUN} mismatch ${SHELL_FORCES_WORK})
set_tests_properties(foamCoupling.shellForces.missing.patches
  foamCoupling.shellForces.missing.distanceTolerance
  foamCoupling.shellForces.moved.mirrorY foamCoupling.shellForces.moved.surfaceModel
  foamCoupling.shellForces.mismatch
  PROPERTIES FIXTURES_REQUIRED shellForcesMesh)
# (8) Below maxUnmappedFraction (1 here) the run goes on with the faces included and reported
shell_forces_test(tolerated REQUIRED shellForcesMesh SETUP shellForcesTolerated
  COMMAND ${SHELL_FORCES_RUN} tolerated ${SHELL_FORCES_WORK})
shell_forces_test(tolerated.check REQUIRED shellForcesTolerated
  COMMAND ${SHELL_FORCES_CHECK} tolerated ${SHELL_FORCES_WORK}/tolerated)
# (9) Many coordinates: the convergence test is the scaled one of the coupled solver
shell_forces_test(legendre REQUIRED shellForcesMesh SETUP shellForcesLegendre
  COMMAND ${SHELL_FORCES_RUN} legendre ${SHELL_FORCES_WORK})
shell_forces_test(legendre.check REQUIRED "shellForcesLegendre;shellForcesSerial"
  COMMAND ${SHELL_FORCES_CHECK} legendre ${SHELL_FORCES_WORK}/legendre ${SHELL_FORCES_WORK}/serial)
# The mapping failure writes result.json (writtenAt mappingFailure, the counts)
add_test(NAME foamCoupling.shellForces.mismatch.check
  COMMAND ${SHELL_FORCES_CHECK} mismatch ${SHELL_FORCES_WORK}/mismatch)
set_tests_properties(foamCoupling.shellForces.mismatch.check PROPERTIES
  FIXTURES_REQUIRED shellForcesMismatch)
set_tests_properties(foamCoupling.shellForces.mismatch PROPERTIES
  FIXTURES_SETUP shellForcesMismatch)

# The fuzz of the C++ tools' inputs (tests/foamCoupling/fuzz/fuzz.py): the quick,
# deterministic subset (60 cases, about 12 s) of mutated shellProperties, shellForces
# entries and command-line options; every one must end in an error naming the key, the
# option or the file. Its shellForces cases run simpleFoam on the meshed shellForcesCase.
# The full run (about 800 cases): fuzz.py --subset full (docs/reliability.md).
add_test(NAME foamCoupling.fuzz.quick
  COMMAND ${SNAPFOAM_CHECK_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz.py
          --apps $<TARGET_FILE_DIR:shellSurface> --work ${CMAKE_CURRENT_BINARY_DIR}/fuzz/quick
          --mesh ${SHELL_FORCES_WORK}/mesh --subset quick --jobs 2)
set_tests_properties(foamCoupling.fuzz.quick PROPERTIES
  ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT}"
  FIXTURES_REQUIRED shellForcesMesh
  RESOURCE_LOCK shellForcesCores
  TIMEOUT 120)
