# The velocity loop driver (scripts/velocityLoop.py) on the tiny case loopCase: a small
# softened shell in a laminar half domain (~6k cells), 0 -> 2 -> 0 m/s in steps of 1 m/s
# (three flow solves and the unloaded end, about 10 s a loop). The checks are the
# subcommands of velocityLoopTest.py, each in its own copy of the case in
# <build>/tests/foamCoupling/velocityLoop/<check>. Included from
# tests/foamCoupling/CMakeLists.txt (uses SNAPFOAM_FOAM_TEST_ENVIRONMENT from there).
# SPDX-License-Identifier: GPL-3.0-or-later
#
#   velocityLoop.run           the loop to the end: loop.csv (one row per velocity), loop.json
#                              finished, drag grows on the way up, each step starts from the
#                              previous equilibrium, shapes/*.vtp + shapes.pvd, loop.png
#   velocityLoop.resume        --max-steps 1, then again: resumes after 1 step, record unchanged
#   velocityLoop.kill          SIGKILL of the process group in step 1, restart resumes, finishes
#   velocityLoop.meshFailure   snappyHexMesh fails (locationInMesh outside): exit != 0 naming the
#                              stage and its log, the finished step kept; fixed, it resumes
#   velocityLoop.notConverged  endTime 3: result.json converged false -> exit != 0, "not converged"
#   velocityLoop.missingKey    no Umax in system/velocityLoop: "missing entry 'Umax'"

find_program(SNAPFOAM_SIMPLEFOAM simpleFoam)
find_program(SNAPFOAM_SNAPPYHEXMESH snappyHexMesh)
find_program(SNAPFOAM_MAPFIELDS mapFields)
# Debian's python3: the driver's plot needs its matplotlib (scripts/environment.sh)
set(SNAPFOAM_LOOP_PYTHON /usr/bin/python3)
if(NOT SNAPFOAM_BLOCKMESH OR NOT SNAPFOAM_SIMPLEFOAM OR NOT SNAPFOAM_SNAPPYHEXMESH
   OR NOT SNAPFOAM_MAPFIELDS OR NOT EXISTS ${SNAPFOAM_LOOP_PYTHON})
  message(STATUS "velocityLoop tests: blockMesh, snappyHexMesh, mapFields, simpleFoam or /usr/bin/python3 missing")
  return()
endif()

# velocity_loop_test(<check> <timeout in s>)
function(velocity_loop_test check timeout)
  add_test(NAME foamCoupling.velocityLoop.${check}
    COMMAND ${SNAPFOAM_LOOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/velocityLoopTest.py ${check}
            --work ${CMAKE_CURRENT_BINARY_DIR}/velocityLoop
            --apps $<TARGET_FILE_DIR:shellStep>
            --lib $<TARGET_FILE_DIR:snapfoamFoamCoupling>)
  set_tests_properties(foamCoupling.velocityLoop.${check} PROPERTIES
    ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT};PWD=${CMAKE_CURRENT_BINARY_DIR}"
    TIMEOUT ${timeout})
endfunction()

velocity_loop_test(run 120)
velocity_loop_test(resume 180)
velocity_loop_test(kill 180)
velocity_loop_test(meshFailure 180)
velocity_loop_test(notConverged 90)
velocity_loop_test(missingKey 30)
