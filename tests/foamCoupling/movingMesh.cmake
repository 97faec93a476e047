# The moving-mesh coupled solver (apps/shellSimpleFoam, scheme movingMesh) on
# tests/foamCoupling/snapCase: agreement with the fixed point, serial against -np 2, a
# motion too large for the mesh, bad inputs, the mesh-quality rule, a loop of capped
# (not converged) solves, the driver's stop on a diverging solve,
# the scaled force settling with six coordinates, the first update after a uniform and
# after a solved start flow (tests/foamCoupling/movingMeshTest.py says what each
# compares). Included from tests/foamCoupling/CMakeLists.txt after velocityLoop.cmake
# (its tools fixture: a missing tool fails velocityLoop.tools).
# SPDX-License-Identifier: GPL-3.0-or-later
foreach(check agree parallel remesh inputs quality capped diverged manyCoordinates warmStart)
  add_test(NAME foamCoupling.movingMesh.${check}
    COMMAND ${SNAPFOAM_LOOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/movingMeshTest.py ${check}
            --work ${CMAKE_CURRENT_BINARY_DIR}/movingMesh
            --apps $<TARGET_FILE_DIR:shellStep>
            --lib $<TARGET_FILE_DIR:snapfoamFoamCoupling>)
  set_tests_properties(foamCoupling.movingMesh.${check} PROPERTIES
    ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT};PWD=${CMAKE_CURRENT_BINARY_DIR}"
    TIMEOUT 600
    FIXTURES_REQUIRED velocityLoopTools)
endforeach()
