# The coupled snap, end to end (tests/foamCoupling/snapLoopTest.py): the velocity loop on
# tests/foamCoupling/snapCase, a small soft shell that snaps through near 3 m/s and back
# near 1.5 m/s, run to the end with each coupling scheme (about 40 flow solves of 14k
# cells, 3-5 min each); the snap velocities are checked against the folds of the shell
# under the measured forces frozen in direction (shellEquilibria -loadDirection), the
# landing states against the exhaustive equilibria and the unloading path, and loop.json,
# loop.csv and loop.png against each other. Included from tests/foamCoupling/CMakeLists.txt
# after velocityLoop.cmake (its tools fixture: a missing tool fails velocityLoop.tools).
# SPDX-License-Identifier: GPL-3.0-or-later
#
#   snapLoop.fixedPoint          the consistent fixed point (a fresh mesh per solve)
#   snapLoop.lagged              the paper's scheme (a snap re-solved to the consistent state)
#   snapLoop.laggedFollow        the paper's scheme left to itself (lagSnaps follow: the snapped
#                                shape kept, the next velocity solved around it; about 2 min)
#   snapLoop.movingMesh          one coupled solve per velocity, the mesh moving with the
#                                shell (shellSimpleFoam)
#   snapLoop.movingMeshAdaptive  the default of cases/aileron: movingMesh with the adaptive
#                                schedule (each snap bisected to 0.25 m/s)

foreach(variant fixedPoint lagged laggedFollow movingMesh movingMeshAdaptive)
  string(REGEX REPLACE "(Adaptive|Follow)$" "" scheme ${variant})
  set(schedule uniform)
  if(variant MATCHES "Adaptive$")
    set(schedule adaptive)
  endif()
  set(lagSnaps resolve)
  if(variant MATCHES "Follow$")
    set(lagSnaps follow)
  endif()
  add_test(NAME foamCoupling.snapLoop.${variant}
    COMMAND ${SNAPFOAM_LOOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/snapLoopTest.py ${scheme}
            --schedule ${schedule} --lag-snaps ${lagSnaps}
            --work ${CMAKE_CURRENT_BINARY_DIR}/snapLoop
            --apps $<TARGET_FILE_DIR:shellStep>
            --lib $<TARGET_FILE_DIR:snapfoamFoamCoupling>)
  set_tests_properties(foamCoupling.snapLoop.${variant} PROPERTIES
    ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT};PWD=${CMAKE_CURRENT_BINARY_DIR}"
    TIMEOUT 1800
    FIXTURES_REQUIRED velocityLoopTools)
endforeach()
