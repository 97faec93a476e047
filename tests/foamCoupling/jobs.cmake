# Past one machine (issue 11): flow solves over MPI with a hostfile (SNAPFOAM_MPI_HOSTFILE,
# scripts/snapfoamloop/foamrun.py) and a study's independent solves as one Slurm job array
# (scripts/studyJobs.py, scripts/snapfoamloop/jobs.py); tests/foamCoupling/jobsTest.py, one
# subcommand per test, each in <build>/tests/foamCoupling/jobs/<check>. Included from
# tests/foamCoupling/CMakeLists.txt after velocityLoop.cmake (SNAPFOAM_LOOP_PYTHON,
# SNAPFOAM_FOAM_TEST_ENVIRONMENT, the velocityLoopTools fixture).
# SPDX-License-Identifier: GPL-3.0-or-later
#
#   jobs.hostfile       (no tools, no MPI) the mpirun command lines with and without a
#                       hostfile; a missing/unreadable hostfile, a host without slots=, np
#                       above the slots: errors naming the file (and both numbers); the runner's
#                       decomposePar / mpirun --hostfile / reconstructPar; no meshing on a bad one
#   jobs.hostfileSolve  a real np-2 solve of loopCase with a hostfile (localhost slots=2): mpirun
#                       called with --hostfile FILE -np 2, two processes (~5 s)
#   jobs.sbatch         (no OpenFOAM run) the generated array.sbatch: bash -n, every directive
#                       (--array, --ntasks, --time, --mem, --output per task, throttle), the
#                       per-task command, tasks.json; sweeps, requests.json, bad inputs refused
#   jobs.local          3 loopCase tasks, --local 2 through the same array.sbatch: one fails and
#                       is reported by index with its log; fixed, the rerun runs only it; collect
#                       idempotent (~10 s)

function(jobs_test check timeout)
  add_test(NAME foamCoupling.jobs.${check}
    COMMAND ${SNAPFOAM_LOOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/jobsTest.py ${check}
            --work ${CMAKE_CURRENT_BINARY_DIR}/jobs
            --apps $<TARGET_FILE_DIR:shellStep>
            --lib $<TARGET_FILE_DIR:snapfoamFoamCoupling>)
  set_tests_properties(foamCoupling.jobs.${check} PROPERTIES
    ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT};PWD=${CMAKE_CURRENT_BINARY_DIR}"
    TIMEOUT ${timeout})
  if(ARGN)
    set_tests_properties(foamCoupling.jobs.${check} PROPERTIES FIXTURES_REQUIRED "${ARGN}")
  endif()
endfunction()

jobs_test(hostfile 60)
jobs_test(sbatch 120)
jobs_test(hostfileSolve 300 velocityLoopTools)
jobs_test(local 600 velocityLoopTools)
