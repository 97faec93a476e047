# Tests of the OpenFOAM side: the toolchain (foamToolchainCheck, fvCFDCheck) and the
# dictionary readers of snapfoam::foamCoupling.
# SPDX-License-Identifier: GPL-3.0-or-later

set(SNAPFOAM_FOAM_TEST_ENVIRONMENT
  # What scripts/environment.sh sets, so that a bare `ctest` works too.
  WM_PROJECT_DIR=/usr/share/openfoam
  OMPI_ALLOW_RUN_AS_ROOT=1
  OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1)
set(SNAPFOAM_EXPECT ${CMAKE_COMMAND} -P ${CMAKE_CURRENT_SOURCE_DIR}/expectOutput.cmake)

# snapfoam_foam_test(<name> <success|failure> <regex> <command>...)
function(snapfoam_foam_test name expect regex)
  add_test(NAME foamCoupling.${name}
    COMMAND ${CMAKE_COMMAND} -DEXPECT=${expect} -DMATCH=${regex}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/expectOutput.cmake -- ${ARGN})
  # PWD as well: OpenFOAM warns when it differs from the working directory.
  set_tests_properties(foamCoupling.${name} PROPERTIES
    ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT};PWD=${CMAKE_CURRENT_BINARY_DIR}"
    TIMEOUT 60)
endfunction()

foreach(app dictionaryReadingTest fvCFDCheck)
  add_executable(${app} ${app}/${app}.C)
  target_link_libraries(${app} PRIVATE OpenFOAM::finiteVolume snapfoam::foamCoupling)
  # The apps' warning set (apps/CMakeLists.txt): our own code, warnings are errors.
  target_compile_options(${app} PRIVATE -Wall -Wextra -Wno-unused-parameter
                                        $<$<BOOL:${SNAPFOAM_WERROR}>:-Werror>)
endforeach()
target_link_libraries(fvCFDCheck PRIVATE
  OpenFOAM::incompressibleTurbulenceModels OpenFOAM::forces Eigen3::Eigen)

# The case is copied into the build tree before the tests that use it, as blockMesh writes.
set(case ${CMAKE_CURRENT_BINARY_DIR}/case)
add_test(NAME foamCoupling.case.copy
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/case ${case})
set_tests_properties(foamCoupling.case.copy PROPERTIES FIXTURES_SETUP foamCase)

snapfoam_foam_test(toolchainCheck success "youngsModulus.*thickness.*nModes.*End"
  $<TARGET_FILE:foamToolchainCheck> -case ${case})
set_tests_properties(foamCoupling.toolchainCheck PROPERTIES FIXTURES_REQUIRED foamCase)

# snapfoam_require_tools(<group> <fixture> <program>...): find each program (cache variable
# SNAPFOAM_TOOL_<program>) and add the test foamCoupling.<group>.tools, the setup of
# <fixture>, which fails with "<program> not found" when one is missing. The tests of the
# group require <fixture>: a missing tool fails the suite instead of dropping its tests.
function(snapfoam_require_tools group fixture)
  set(pairs)
  foreach(program IN LISTS ARGN)
    find_program(SNAPFOAM_TOOL_${program} ${program})
    list(APPEND pairs "${program}=${SNAPFOAM_TOOL_${program}}")
  endforeach()
  add_test(NAME foamCoupling.${group}.tools
    COMMAND ${CMAKE_COMMAND} -DREQUIRE_TOOLS=${group}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/expectOutput.cmake -- ${pairs})
  set_tests_properties(foamCoupling.${group}.tools PROPERTIES FIXTURES_SETUP ${fixture})
endfunction()

# velocityLoop.cmake tests this variable itself
find_program(SNAPFOAM_BLOCKMESH blockMesh)
snapfoam_require_tools(case foamTools blockMesh)
snapfoam_foam_test(case.blockMesh success "End" ${SNAPFOAM_TOOL_blockMesh} -case ${case})
set_tests_properties(foamCoupling.case.blockMesh PROPERTIES
  FIXTURES_REQUIRED "foamCase;foamTools" FIXTURES_SETUP foamMesh)
# 2x2x2 cells of a 0.1 m cube
snapfoam_foam_test(fvCFDCheck success "cells: 8[^0-9].*volume: 0\\.001[^0-9].*volume \\(Eigen\\): 0\\.001[^0-9]"
  $<TARGET_FILE:fvCFDCheck> -case ${case})
set_tests_properties(foamCoupling.fvCFDCheck PROPERTIES FIXTURES_REQUIRED "foamCase;foamMesh")

# Dictionary readers: each failure must name the keyword and the value as written.
set(input ${CMAKE_CURRENT_SOURCE_DIR}/dictionaryReadingTest/readerInput)
set(reader $<TARGET_FILE:dictionaryReadingTest> ${input})
snapfoam_foam_test(read.positiveScalar success "positive = 2\\.5[^0-9]" ${reader} positiveScalar positive)
snapfoam_foam_test(read.labelAsScalar success "integerValued = 4[^0-9]" ${reader} positiveScalar integerValued)
snapfoam_foam_test(read.finiteNegative success "negative = -1\\.5[^0-9]" ${reader} finiteScalar negative)
snapfoam_foam_test(read.positiveLabel success "integerValued = 4[^0-9]" ${reader} positiveLabel integerValued)
snapfoam_foam_test(read.list success "list = 3\\(1 2.5 -3\\)" ${reader} scalarList list)
snapfoam_foam_test(read.sizedList success "sizedList = 3\\(1 2 3\\)" ${reader} scalarList sizedList)
snapfoam_foam_test(read.uniformList success "uniformList = 2\\{0.5\\}" ${reader} scalarList uniformList)
snapfoam_foam_test(read.emptyList success "emptyList = 0\\(\\)" ${reader} scalarList emptyList)

snapfoam_foam_test(read.missingKey failure "FOAM FATAL IO ERROR.*Missing entry 'missingThing'"
  ${reader} positiveScalar missingThing)
snapfoam_foam_test(read.notANumber failure "Entry 'notANumber' in dictionary .*readerInput\" \\(line 9\\): value 'abc' is not a number"
  ${reader} positiveScalar notANumber)
snapfoam_foam_test(read.twoValues failure "Entry 'twoValues'.*value '1 2' is not a single number"
  ${reader} finiteScalar twoValues)
snapfoam_foam_test(read.negative failure "Entry 'negative'.*value '-1.5' is not positive"
  ${reader} positiveScalar negative)
snapfoam_foam_test(read.zero failure "Entry 'zero'.*value '0' is not positive"
  ${reader} positiveScalar zero)
snapfoam_foam_test(read.subDict failure "Entry 'subDict'.*is a sub-dictionary"
  ${reader} positiveScalar subDict)
snapfoam_foam_test(read.nonInteger failure "Entry 'nonInteger'.*value '2.5' is not an integer"
  ${reader} positiveLabel nonInteger)
snapfoam_foam_test(read.zeroLabel failure "Entry 'zero'.*value '0' is not positive"
  ${reader} positiveLabel zero)
snapfoam_foam_test(read.listOfWords failure "Entry 'badList'.*value '\\(1 a 3\\)' is not a list of numbers"
  ${reader} scalarList badList)
snapfoam_foam_test(read.listSize failure "Entry 'wrongSizeList'.*declares 3 values but has 2"
  ${reader} scalarList wrongSizeList)
snapfoam_foam_test(read.scalarAsList failure "Entry 'positive'.*is not a list of numbers"
  ${reader} scalarList positive)
snapfoam_foam_test(read.word success "aWord = largeRotation" ${reader} surfaceModelWord aWord)
snapfoam_foam_test(read.switch success "aSwitch = true" ${reader} switch aSwitch)
snapfoam_foam_test(read.numberAsWord failure "Entry 'positive'.*value '2.5' is not a word"
  ${reader} word positive)
snapfoam_foam_test(read.listAsWord failure "Entry 'wordList'.*value '\\(a b\\)' is not a single word"
  ${reader} word wordList)
snapfoam_foam_test(read.wordNotAllowed failure "Entry 'notASwitch'.*value 'maybe' is not one of largeRotation, shallow"
  ${reader} surfaceModelWord notASwitch)
snapfoam_foam_test(read.notASwitch failure "Entry 'notASwitch'.*value 'maybe' is not a switch"
  ${reader} switch notASwitch)
snapfoam_foam_test(read.numberAsSwitch failure "Entry 'zero'.*value '0' is not a switch"
  ${reader} switch zero)
include(${CMAKE_CURRENT_SOURCE_DIR}/shellEquilibria.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/shellForces.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/snappyShell.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/velocityLoop.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/couplingUpdate.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/snapLoop.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/movingMesh.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/scaleFields.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/continuation.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/jobs.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/report.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/flowHardCases.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/velocityStep.cmake)

# bench/turbulenceModel.py's kOmegaSST variant of the case, read back by OpenFOAM (seconds).
add_test(NAME foamCoupling.turbulenceVariant
  COMMAND ${SNAPFOAM_LOOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/turbulenceVariantTest.py
          --work ${CMAKE_CURRENT_BINARY_DIR}/turbulenceVariant)
set_tests_properties(foamCoupling.turbulenceVariant PROPERTIES
  ENVIRONMENT "${SNAPFOAM_FOAM_TEST_ENVIRONMENT};PWD=${CMAKE_CURRENT_BINARY_DIR}" TIMEOUT 120)

# bench/wallTreatment.py's y+ reading and statistics on a fabricated ascii case (about a second).
add_test(NAME foamCoupling.wallTreatment
  COMMAND ${SNAPFOAM_LOOP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/wallTreatmentTest.py
          --work ${CMAKE_CURRENT_BINARY_DIR}/wallTreatment)
set_tests_properties(foamCoupling.wallTreatment PROPERTIES TIMEOUT 60)
