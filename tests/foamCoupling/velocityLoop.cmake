# The velocity loop driver (scripts/velocityLoop.py) on the tiny case loopCase: a small
# softened shell in a laminar half domain (~6k cells), 0 -> 2 -> 0 m/s in steps of 1 m/s
# (three flow solves and the unloaded end, about 10 s a loop). The checks are the
# subcommands of velocityLoopTest.py, each in its own copy of the case in
# <build>/tests/foamCoupling/velocityLoop/<check>. Included from
# tests/foamCoupling/CMakeLists.txt (uses SNAPFOAM_FOAM_TEST_ENVIRONMENT from there).
# SPDX-License-Identifier: GPL-3.0-or-later
#
#   velocityLoop.tools         every tool the checks need is there: a missing one FAILS
#   velocityLoop.run           the loop to the end: loop.csv (one row per velocity), loop.json
#                              finished, drag grows on the way up, each step starts from the
#                              previous equilibrium, shapes/*.vtp + shapes.pvd, loop.png, the
#                              inlet k = 1.5 (I U)^2 of system/flowConditions' intensity
#   velocityLoop.resume        --max-steps 1, then again: resumes after 1 step, record unchanged
#   velocityLoop.kill          SIGKILL of the process group in step 1, restart resumes, finishes
#   velocityLoop.faults        fixedPoint loop SIGKILLed at 5 moments in a row (unloaded state,
#                              meshing, mapping, solving, writing), resumed after each: the
#                              record equals an uninterrupted run's bit for bit
#   velocityLoop.faultsMovingMesh  the same for the default combination of cases/aileron
#                              (scheme movingMesh, schedule adaptive): the unloaded state,
#                              meshing, inside shellSimpleFoam on the fresh and on a moved
#                              mesh, mapping onto the moved mesh, writing
#   velocityLoop.meshFailure   snappyHexMesh fails (a failing one on PATH): exit 1 naming the
#                              stage and its log, the finished step kept; fixed, it resumes
#   velocityLoop.mapFailure    mapFields fails: uniform starts, recorded (solves.csv mapped,
#                              mapReason; loop.csv mapFieldsFailures), the loop finishes
#   velocityLoop.safeRetry     checkMesh fails once: the solve is redone with the safe settings,
#                              counted (solves.csv attempt, loop.csv and loop.json safeRetries)
#   velocityLoop.plotFailure   a plot that fails: steps kept, loop.json plotError, no stale
#                              loop.png, exit 3; with the plot fixed, drawn and exit 0
#   velocityLoop.notConverged  endTime 3: result.json converged false -> exit != 0, "not converged"
#   velocityLoop.missingKey    no Umax in system/velocityLoop: "missing entry 'Umax'"
#   velocityLoop.fixedPoint    scheme fixedPoint to the end: consistent steps, scheme columns
#   velocityLoop.stall         tolerance 1e-9: stalled/capped recorded with its spread, loop goes on
#   velocityLoop.decompose     decomposeParDict for np 1, 2, 3 + decomposePar; a step with --np 3
#   velocityLoop.fingerprint   each input changed (a list written in the test: controlDict,
#                              fvSolution, snappyHexMeshDict, flowConditions, shellProperties,
#                              shellCoupling, dynamicMeshDict, fvSchemes, ...) refuses the
#                              resume naming that file alone; --np may change
#   velocityLoop.corrupt       half-written / altered / empty progress.json refused (--fresh)
#   velocityLoop.lock          a second loop in the case refuses (pid named); stale lock taken over
#   velocityLoop.spaces        a case path with spaces and quotes (lagged and movingMesh)
#   velocityLoop.aileronDefault  cases/aileron/system/velocityLoop read by the driver's reader:
#                              a consistent scheme (not lagged) is the default (no tools)
#   velocityLoop.coupling      the schemes on a scripted context: snap on pass 2 (asserted), stall,
#                              cap, divergence (no tools)
#   velocityLoop.curledStart   two stable unloaded states (degree-5 aileron): the loop starts
#                              from the most curled; loopCase recorded monostable
#   velocityLoop.manyCoordinatesStart  9 Legendre coordinates: the start from the
#                              tip-load study's states (not exhaustive), --start flattest
#   velocityLoop.schedule      uniform and adaptive schedules on a scripted two-branch shell:
#                              snaps bracketed to snapResolution, decisions from the record (no tools)
#   velocityLoop.fuzz          scripts/fuzzInputs.py --quick: mutated system/velocityLoop,
#                              flowConditions and options end in a named error (no tools)

# Debian's python3: the driver's plot needs its matplotlib (scripts/environment.sh)
set(SNAPFOAM_LOOP_PYTHON /usr/bin/python3)
if(NOT EXISTS ${SNAPFOAM_LOOP_PYTHON})
  message(WARNING "velocityLoop tests: ${SNAPFOAM_LOOP_PYTHON} is missing: the tests will fail")
endif()

# velocity_loop_test(<check> <timeout in s> [needs tools])
function(velocity_loop_test check timeout)
  add_test(NAME foamCoupling.velocityLoop.${check}
    COMMAND ${SNAPFOAM_LOOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/velocityLoopTest.py ${check}
            --work ${CMAKE_CURRENT_BINARY_DIR}/velocityLoop
            --apps $<TARGET_FILE_DIR:shellStep>
            --lib $<TARGET_FILE_DIR:snapfoamFoamCoupling>)
  set_tests_properties(foamCoupling.velocityLoop.${check} PROPERTIES
    ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT};PWD=${CMAKE_CURRENT_BINARY_DIR}"
    TIMEOUT ${timeout})
  if(ARGN)
    set_tests_properties(foamCoupling.velocityLoop.${check} PROPERTIES FIXTURES_REQUIRED velocityLoopTools)
  endif()
endfunction()

# The OpenFOAM tools are looked up when the tests run, not here: a missing tool
# is a failed test (velocityLoop.tools), never a silently skipped one.
velocity_loop_test(tools 30)
set_tests_properties(foamCoupling.velocityLoop.tools PROPERTIES FIXTURES_SETUP velocityLoopTools)
velocity_loop_test(run 120 tools)
velocity_loop_test(resume 180 tools)
velocity_loop_test(kill 180 tools)
velocity_loop_test(faults 300 tools)
velocity_loop_test(faultsMovingMesh 300 tools)
velocity_loop_test(meshFailure 180 tools)
velocity_loop_test(mapFailure 120 tools)
velocity_loop_test(safeRetry 120 tools)
velocity_loop_test(plotFailure 120 tools)
velocity_loop_test(notConverged 90 tools)
velocity_loop_test(missingKey 30 tools)
velocity_loop_test(fixedPoint 180 tools)
velocity_loop_test(stall 180 tools)
velocity_loop_test(decompose 180 tools)
velocity_loop_test(fingerprint 180 tools)
velocity_loop_test(corrupt 180 tools)
velocity_loop_test(lock 180 tools)
velocity_loop_test(spaces 180 tools)
velocity_loop_test(coupling 30)
velocity_loop_test(aileronDefault 30)
velocity_loop_test(curledStart 120 tools)
velocity_loop_test(manyCoordinatesStart 400 tools)

add_test(NAME foamCoupling.velocityLoop.schedule
  COMMAND ${SNAPFOAM_LOOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/scheduleTest.py
          --work ${CMAKE_CURRENT_BINARY_DIR}/velocityLoop/schedule)
set_tests_properties(foamCoupling.velocityLoop.schedule PROPERTIES TIMEOUT 60)

# Settings from an error budget (scripts/chooseSettings.py): tables, choices, --write (no tools)
add_test(NAME foamCoupling.errorBudget
  COMMAND ${SNAPFOAM_LOOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/errorBudgetTest.py
          --work ${CMAKE_CURRENT_BINARY_DIR}/errorBudget)
set_tests_properties(foamCoupling.errorBudget PROPERTIES TIMEOUT 60)

add_test(NAME foamCoupling.velocityLoop.fuzz
  COMMAND ${SNAPFOAM_LOOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/../../scripts/fuzzInputs.py --quick
          --work ${CMAKE_CURRENT_BINARY_DIR}/velocityLoop/fuzz)
set_tests_properties(foamCoupling.velocityLoop.fuzz PROPERTIES TIMEOUT 120)
