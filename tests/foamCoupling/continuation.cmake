# The continuation study's driver side (scripts/continuationStudy.py,
# scripts/snapfoamloop/aerostore.py, plotcontinuation.py) and the study end to end
# (tests/foamCoupling/continuationTest.py, one subcommand per test, each in its own
# copies in <build>/tests/foamCoupling/continuation/<check>). Included from
# tests/foamCoupling/CMakeLists.txt after velocityLoop.cmake (SNAPFOAM_LOOP_PYTHON,
# SNAPFOAM_FOAM_TEST_ENVIRONMENT; its tools fixture: a missing tool fails velocityLoop.tools).
# SPDX-License-Identifier: GPL-3.0-or-later
#
#   continuation.store     (no tools, < 1 s) the store: round trip, corruption refused naming
#                          the file, key reuse, the mesh key's inputs, atomic write, rhoInf, lock
#   continuation.plot      (no tools, ~10 s) continuation.png from synthetic branches.csv and
#                          folds.json with 2 and 4 coordinates
#   continuation.inputs    (no tools) bad or missing system/continuation entries: exit 2 naming them
#   continuation.driver    loopCase, a scripted stand-in for shellContinuation: 4 flow solves of
#                          ~3 s; budget, lock, kill + resume, second run without CFD, tool failure
#   continuation.scaling   loopCase, two flow solves at one shape at 1 and 2 m/s: c = F / lambda
#                          compared (the U^2 scaling the continuation rests on, measured: 8.2%
#                          on this laminar Re 50-100 case, bounded at 10%; continuationTest.py SCALING)
#   continuation.scalingSnap  the same on snapCase at 1.5 and 3 m/s (0.37%, bounded at 2%)
#   continuation.loopVsContinuation.synthetic  (no tools, ~5 s) scripts/compareLoopContinuation.py on
#                          a made-up diagram and two loops whose answers are known by construction
#                          (branches, oscillation between and within steps and about a branch, folds
#                          against brackets, refusals naming the file)
#   continuation.loopVsContinuation.recorded   (no tools, ~5 s) the same on snapCase's committed lagged
#                          loop and continuation (tests/foamCoupling/loopVsContinuation/)
#   continuation.foldAccuracy  (no tools, < 1 s) the committed snapCase folds against the fine velocity
#                          loop's brackets (0.5 m/s; whether the error bar covers it is reported), the
#                          snap-through's frozen-load limit in 2.6-2.8 m/s, the snap-back's none or at its fold
#   continuation.snapStore (no CFD, seconds) shellContinuation on a snapCase study's stored solves
#                          (tests/foamCoupling/snapStore/solves.json): complete, and the checks of
#                          foldAccuracy on folds.json's own frozen-load limits
#   continuation.study     snapCase with build/apps/shellContinuation, to the end: the snap-through
#                          and snap-back folds within 0.5 m/s of the fine velocity loop's brackets
#                          (whether their error bars reach them printed, as foldAccuracy), the
#                          frozen-load limits as foldAccuracy's, from folds.json, a second run
#                          without CFD, continuation.png (only once the shellContinuation target
#                          exists; up to 25 flow solves of 14k cells)

# continuation_test(<check> <timeout in s> [fixtures required])
function(continuation_test check timeout)
  add_test(NAME foamCoupling.continuation.${check}
    COMMAND ${SNAPFOAM_LOOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/continuationTest.py ${check}
            --work ${CMAKE_CURRENT_BINARY_DIR}/continuation
            --apps $<TARGET_FILE_DIR:shellStep>
            --lib $<TARGET_FILE_DIR:snapfoamFoamCoupling>)
  set_tests_properties(foamCoupling.continuation.${check} PROPERTIES
    ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT};PWD=${CMAKE_CURRENT_BINARY_DIR}"
    TIMEOUT ${timeout})
  if(ARGN)
    set_tests_properties(foamCoupling.continuation.${check} PROPERTIES FIXTURES_REQUIRED "${ARGN}")
  endif()
endfunction()

continuation_test(store 30)
continuation_test(plot 60)
continuation_test(inputs 60)
continuation_test(driver 600 velocityLoopTools)
continuation_test(scaling 300 velocityLoopTools)
continuation_test(scalingSnap 300 velocityLoopTools)
continuation_test(foldAccuracy 30)

foreach(check synthetic recorded)
  add_test(NAME foamCoupling.continuation.loopVsContinuation.${check}
    COMMAND ${SNAPFOAM_LOOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/loopVsContinuation/loopVsContinuationTest.py ${check}
            --work ${CMAKE_CURRENT_BINARY_DIR}/continuation/loopVsContinuation)
  set_tests_properties(foamCoupling.continuation.loopVsContinuation.${check} PROPERTIES TIMEOUT 120)
endforeach()

# The end-to-end study needs the C++ tool: a fixture that checks the built
# shellContinuation (a missing one fails the study instead of dropping it; the
# tests are registered whatever is built, so a missing target is a CMake error).
add_test(NAME foamCoupling.continuation.shellContinuation
    COMMAND ${CMAKE_COMMAND} -DREQUIRE_TOOLS=continuation
            -P ${CMAKE_CURRENT_SOURCE_DIR}/expectOutput.cmake -- shellContinuation=$<TARGET_FILE:shellContinuation>)
set_tests_properties(foamCoupling.continuation.shellContinuation PROPERTIES
  FIXTURES_SETUP continuationTool)
continuation_test(study 3600 "velocityLoopTools;continuationTool")
continuation_test(snapStore 120 continuationTool)

# A study's measured solves replayed by shellContinuation, no CFD: the test script
# <name>/<name>Test.py checks what the diagram of docs/results.md section 5 says.
function(store_test name timeout)
  add_test(NAME foamCoupling.continuation.${name}
    COMMAND ${SNAPFOAM_LOOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${name}/${name}Test.py
            --work ${CMAKE_CURRENT_BINARY_DIR}/continuation/${name}
            --apps $<TARGET_FILE_DIR:shellContinuation>
            --lib $<TARGET_FILE_DIR:snapfoamFoamCoupling>)
  set_tests_properties(foamCoupling.continuation.${name} PROPERTIES
    ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT};PWD=${CMAKE_CURRENT_BINARY_DIR}"
    TIMEOUT ${timeout} FIXTURES_REQUIRED continuationTool)
endfunction()

# The paper model's solves (aileronStore/solves.json): a few seconds.
store_test(aileronStore 300)
# The converged 36-coordinate ansatz's finished study: about a minute (N = 36).
store_test(ansatz36Store 600)

# The diagram's stable states checked by the coupled solver (scripts/coupledVerification.py,
# apps/shellSimpleFoam) on the snap test case's stored diagram: 4 coupled solves of 14k cells.
add_test(NAME foamCoupling.continuation.coupledVerification
  COMMAND ${SNAPFOAM_LOOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/coupledVerificationTest.py
          --work ${CMAKE_CURRENT_BINARY_DIR}/continuation/coupledVerification
          --apps $<TARGET_FILE_DIR:shellSimpleFoam>
          --lib $<TARGET_FILE_DIR:snapfoamFoamCoupling>)
set_tests_properties(foamCoupling.continuation.coupledVerification PROPERTIES
  ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT};PWD=${CMAKE_CURRENT_BINARY_DIR}"
  TIMEOUT 1200 FIXTURES_REQUIRED velocityLoopTools)
