# shellEquilibria on the paper's shell, and its errors for bad input: one case
# directory per variant of constant/shellProperties, made at configure time.
# SPDX-License-Identifier: GPL-3.0-or-later

set(good_planform "Lx 0.33; Ly 0.15;")
set(good_stiffness "model normalised; A11 4.59e7; D11 3.82; nu 0.851; beta 1; gamma 0.858;")
set(good_equilibria "equilibria { firstLoad 0; lastLoad 40; nLoads 201; thresholdMaxLoad 60; largeRotationMaxLoad 40; }")

# snapfoam_equilibria_case(<variant> <planform> <stiffness> <equilibria>)
function(snapfoam_equilibria_case variant PLANFORM STIFFNESS EQUILIBRIA)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/shellEquilibriaCases/${variant})
  file(COPY ${CMAKE_CURRENT_SOURCE_DIR}/shellEquilibriaCase/system DESTINATION ${dir})
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/shellEquilibriaCase/shellProperties.in
                 ${dir}/constant/shellProperties @ONLY)
endfunction()

snapfoam_equilibria_case(paper "${good_planform}" "${good_stiffness}" "${good_equilibria}")
snapfoam_equilibria_case(missingLx "Ly 0.15;" "${good_stiffness}" "${good_equilibria}")
snapfoam_equilibria_case(negativeLy "Lx 0.33; Ly -0.15;" "${good_stiffness}" "${good_equilibria}")
snapfoam_equilibria_case(badPoisson "${good_planform}"
  "model normalised; A11 4.59e7; D11 3.82; nu 1.2; beta 1; gamma 0.858;" "${good_equilibria}")
snapfoam_equilibria_case(unbalancedLaminate "${good_planform}"
  "model laminate; E1 1.3e11; E2 9e9; G12 5e9; nu12 0.3; plyThickness 1.25e-4; stacking (0 90);" "${good_equilibria}")
snapfoam_equilibria_case(noEquilibria "${good_planform}" "${good_stiffness}" "")
snapfoam_equilibria_case(nanLoad "${good_planform}" "${good_stiffness}"
  "equilibria { firstLoad 0; lastLoad nan; nLoads 201; thresholdMaxLoad 60; largeRotationMaxLoad 40; }")

set(app $<TARGET_FILE:shellEquilibria>)
set(cases ${CMAKE_CURRENT_BINARY_DIR}/shellEquilibriaCases)
# The run itself: monostable, both thresholds, the outputs written (the plot too).
snapfoam_foam_test(shellEquilibria.paper success
  "monostable.*F2 \\(snap-through.*= [0-9.]+ N.*F1 \\(snap-back.*= [0-9.]+ N.*branches.png.*End"
  ${app} -case ${cases}/paper)
set_tests_properties(foamCoupling.shellEquilibria.paper PROPERTIES
  ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT};SNAPFOAM_PYTHON=/usr/bin/python3;PWD=${CMAKE_CURRENT_BINARY_DIR}")
add_test(NAME foamCoupling.shellEquilibria.outputs
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/shellEquilibriaCase/checkOutputs.py
          ${cases}/paper/postProcessing/shellEquilibria)
set_tests_properties(foamCoupling.shellEquilibria.outputs PROPERTIES DEPENDS foamCoupling.shellEquilibria.paper)

snapfoam_foam_test(shellEquilibria.missingLx failure "Missing entry 'Lx'" ${app} -case ${cases}/missingLx -noPlot)
snapfoam_foam_test(shellEquilibria.negativeLy failure "Entry 'Ly'.*value '-0.15' is not positive"
  ${app} -case ${cases}/negativeLy -noPlot)
snapfoam_foam_test(shellEquilibria.badPoisson failure "not positive definite" ${app} -case ${cases}/badPoisson -noPlot)
snapfoam_foam_test(shellEquilibria.unbalancedLaminate failure "B != 0" ${app} -case ${cases}/unbalancedLaminate -noPlot)
snapfoam_foam_test(shellEquilibria.noEquilibria failure "Missing sub-dictionary 'equilibria'"
  ${app} -case ${cases}/noEquilibria -noPlot)
snapfoam_foam_test(shellEquilibria.nanLoad failure "lastLoad" ${app} -case ${cases}/nanLoad -noPlot)

# shellStep: one quasi-static step from the unloaded state (the paper case + a state).
snapfoam_equilibria_case(step "${good_planform}" "${good_stiffness}" "${good_equilibria}")
file(WRITE ${cases}/step/constant/shellState
  "FoamFile { version 2.0; format ascii; class dictionary; object shellState; }\nq (13.31948966 -39.2826500126 -10.4324677413);\n")
set(step $<TARGET_FILE:shellStep> -case ${cases}/step -noUpdate)
# Zero load from the unloaded equilibrium: converged where it started, no snap.
snapfoam_foam_test(shellStep.unloaded success "converged: followed the load path.*jump [0-9.e+-]+\nq = \\(13.319"
  ${step} -forces "(0 0 0)")
# 5 N at the tip (generalised forces -F dw(Lx,0)/dq): along the curled branch, no snap.
snapfoam_foam_test(shellStep.smallLoad success "jump [0-9.e+-]+\nq = \\(10\\.4"
  ${step} -forces "(-0.272250 -0.0299475 0)")
# 30 N > F2 = 25.9 N: the curled branch ends at a fold on the load path, the step is a snap.
snapfoam_foam_test(shellStep.pastTheFold success "snap at load fraction 0\\.8[0-9]+ \\(fold\\) \\(snap\\)" ${step} -forces "(-1.63350 -0.179685 0)")
# The same with L-BFGS for the landing and a single increment: the same snap.
snapfoam_foam_test(shellStep.pastTheFoldLbfgs success "snap at load fraction 0\\.8[0-9]+ \\(fold\\) \\(snap\\)"
  ${step} -forces "(-1.63350 -0.179685 0)" -minimiser lbfgs -loadIncrements 1)
# -snapDistance was removed (snaps are decided by the load path): an error that says so.
snapfoam_foam_test(shellStep.snapDistanceRemoved failure "-snapDistance was removed"
  ${step} -forces "(0 0 0)" -snapDistance 0.5)
snapfoam_foam_test(shellStep.unknownOption failure "Invalid option: -noSuchOption" ${step} -forces "(0 0 0)" -noSuchOption 1)
snapfoam_foam_test(shellStep.zeroIncrements failure "-loadIncrements '0' is not an integer in \\[1, 10000\\]" ${step} -forces "(0 0 0)" -loadIncrements 0)
snapfoam_foam_test(shellStep.fractionIncrements failure "-loadIncrements '2.5' is not an integer" ${step} -forces "(0 0 0)" -loadIncrements 2.5)
snapfoam_foam_test(shellStep.hugeForce failure "-forces: value 1 = 1e\\+300 is not a finite generalised force" ${step} -forces "(1e300 0 0)")
snapfoam_foam_test(shellStep.noForces failure "Missing option -forces" ${step})
snapfoam_foam_test(shellStep.wrongSize failure "-forces has 2 values, the kinematics has 3" ${step} -forces "(1 2)")
snapfoam_foam_test(shellStep.badMinimiser failure "Unknown -minimiser simplex" ${step} -forces "(0 0 0)" -minimiser simplex)

# Dead load frozen in direction: c = the tip load per newton (-dw(Lx,0)/dq), so the folds are F1 and F2.
set(frozen $<TARGET_FILE:shellEquilibria> -case ${cases}/step -loadDirection "(-0.05445 -0.0059895 0)")
snapfoam_foam_test(shellEquilibria.frozenLoad success
  "3 branch\\(es\\), 2 fold\\(s\\) at lambda = 14\\.3[0-9]* \\(min\\), 25\\.8[0-9]* \\(max\\).*2 stable.*frozenLoad.json.*End"
  ${frozen} -lambdaMax 40 -lambda 20)
snapfoam_foam_test(shellEquilibria.frozenLoadNoLambdaMax failure "Missing option -lambdaMax" ${frozen})
snapfoam_foam_test(shellEquilibria.frozenLoadWrongSize failure "-loadDirection has 2 values, the kinematics has 3"
  $<TARGET_FILE:shellEquilibria> -case ${cases}/step -loadDirection "(1 2)" -lambdaMax 40)
snapfoam_foam_test(shellEquilibria.frozenLoadZeroDirection failure "load direction must be finite and non-zero"
  $<TARGET_FILE:shellEquilibria> -case ${cases}/step -loadDirection "(0 0 0)" -lambdaMax 40)

# Every equilibrium for any kinematics (-allEquilibria, total-degree homotopy) against
# PHCpack on the same polynomial systems: the paper's ansatz, five even terms, four +
# a twist odd in y, at 0 and 20 N (tests/foamCoupling/homotopyCheck.py, about 40 s).
add_test(NAME foamCoupling.shellEquilibria.homotopyAgainstPHCpack
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/homotopyCheck.py ${app}
          ${CMAKE_CURRENT_SOURCE_DIR}/shellEquilibriaCase ${CMAKE_CURRENT_BINARY_DIR}/homotopyCheck)
set_tests_properties(foamCoupling.shellEquilibria.homotopyAgainstPHCpack PROPERTIES
  ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT};PWD=${CMAKE_CURRENT_BINARY_DIR}"
  PASS_REGULAR_EXPRESSION "homotopyCheck: OK"
  FAIL_REGULAR_EXPRESSION "homotopyCheck: FAILED|Traceback"
  TIMEOUT 300)

# A richer ansatz (complete degree 5 and 6, no univariate elimination): the thresholds
# of the traced tip-load path checked by the homotopy at fixed loads, and F1 from the
# branch landed on at F2 (tests/foamCoupling/richerAnsatzCheck.py, about 40 s alone).
add_test(NAME foamCoupling.shellEquilibria.richerAnsatzThresholds
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/richerAnsatzCheck.py ${app}
          ${CMAKE_CURRENT_BINARY_DIR}/richerAnsatzCheck)
set_tests_properties(foamCoupling.shellEquilibria.richerAnsatzThresholds PROPERTIES
  ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT};PWD=${CMAKE_CURRENT_BINARY_DIR}"
  PASS_REGULAR_EXPRESSION "richerAnsatzCheck: OK"
  FAIL_REGULAR_EXPRESSION "richerAnsatzCheck: FAILED|Traceback"
  TIMEOUT 600)

# The "model only what the scene needs" rule of ansatzStudy.py --choose on
# synthetic stored studies with known answers (no tools, a second).
add_test(NAME foamCoupling.ansatzChoose
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/ansatzChooseTest.py ${CMAKE_CURRENT_BINARY_DIR}/ansatzChoose)
set_tests_properties(foamCoupling.ansatzChoose PROPERTIES
  PASS_REGULAR_EXPRESSION "ansatzChooseTest: OK"
  FAIL_REGULAR_EXPRESSION "ansatzChooseTest: FAILED|Traceback"
  TIMEOUT 60)
