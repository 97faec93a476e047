# The one shell update of the coupling schemes (issue 9): apps/shellCouplingUpdate, the
# fixed point's replay of ShellCouplingIteration (shellSimpleFoam's update), the
# accelerator of system/velocityLoop. tests/foamCoupling/couplingUpdateTest.py says what
# each check compares. Included from tests/foamCoupling/CMakeLists.txt after
# velocityLoop.cmake (its tools fixture and SNAPFOAM_LOOP_PYTHON).
# SPDX-License-Identifier: GPL-3.0-or-later
#
#   couplingUpdate.replay          the tool on a scripted history of the snapCase shell (no
#                                  flow): constant/Aitken factors by hand, also after a fold
#                                  approach; IQN-ILS secant pairs; resume; a foreign history
#   couplingUpdate.iqnLoop         the fixedPoint loop with IQN-ILS on loopCase, consistent,
#                                  its recorded passes replayed pass for pass
#   couplingUpdate.badAccelerator  a bad accelerator / maxColumns refused naming the key
foreach(check replay iqnLoop badAccelerator)
  add_test(NAME foamCoupling.couplingUpdate.${check}
    COMMAND ${SNAPFOAM_LOOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/couplingUpdateTest.py ${check}
            --work ${CMAKE_CURRENT_BINARY_DIR}/couplingUpdate
            --apps $<TARGET_FILE_DIR:shellStep>
            --lib $<TARGET_FILE_DIR:snapfoamFoamCoupling>)
  set_tests_properties(foamCoupling.couplingUpdate.${check} PROPERTIES
    ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT};PWD=${CMAKE_CURRENT_BINARY_DIR}"
    TIMEOUT 300
    FIXTURES_REQUIRED velocityLoopTools)
endforeach()
