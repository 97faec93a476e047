# The velocity step as a knob of the error budget (scripts/chooseSettings.py,
# scripts/snapfoamloop/errorbudget.py): candidate steps, their schedules, the bracket model
# against the velocity-schedule study, --write of a step (velocityStepTest.py; no tools).
# Included from tests/foamCoupling/CMakeLists.txt after velocityLoop.cmake (its python).
# SPDX-License-Identifier: GPL-3.0-or-later
add_test(NAME foamCoupling.errorBudget.velocityStep
  COMMAND ${SNAPFOAM_LOOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/velocityStepTest.py
          --work ${CMAKE_CURRENT_BINARY_DIR}/errorBudget/velocityStep)
set_tests_properties(foamCoupling.errorBudget.velocityStep PROPERTIES TIMEOUT 60)
