# snapfoam: reduced-shell model of a pre-stressed aileron coupled to OpenFOAM.
# SPDX-License-Identifier: GPL-3.0-or-later
cmake_minimum_required(VERSION 3.18)
project(snapfoam VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

option(SNAPFOAM_WITH_OPENFOAM "Build the OpenFOAM coupling and utilities" ON)
option(SNAPFOAM_BUILD_TESTS "Build the GoogleTest suite" ON)
# Checks of our own code (docs/sanitizers.md): warnings are errors in all of it
# (the shell library, its tests and benches, the OpenFOAM coupling library and
# the apps; OpenFOAM's headers are system headers, so their warnings do not
# count); the sanitizer build instruments the shell targets only (not the
# OpenFOAM-linked code, whose libraries are not instrumented).
option(SNAPFOAM_WERROR "Warnings are errors in our own code (src, apps, tests/shell, bench)" ON)
option(SNAPFOAM_SANITIZE "AddressSanitizer + UndefinedBehaviorSanitizer for src/shell, tests/shell and bench" OFF)
if(SNAPFOAM_SANITIZE AND SNAPFOAM_WITH_OPENFOAM)
  message(FATAL_ERROR "SNAPFOAM_SANITIZE instruments the shell library only: configure a separate build with "
                      "-DSNAPFOAM_WITH_OPENFOAM=OFF (scripts/sanitizerCheck.sh does)")
endif()

# snapfoam_shell_checks(<target>): the warning and sanitizer flags of our own code.
function(snapfoam_shell_checks target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(SNAPFOAM_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(SNAPFOAM_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=all)
    # The runtime is needed by whatever links the instrumented library.
    get_target_property(type ${target} TYPE)
    if(type STREQUAL "EXECUTABLE")
      target_link_options(${target} PRIVATE -fsanitize=address,undefined)
    else()
      target_link_options(${target} INTERFACE -fsanitize=address,undefined)
    endif()
  endif()
endfunction()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_subdirectory(src/shell)
if(SNAPFOAM_WITH_OPENFOAM)
  find_package(OpenFOAM REQUIRED)
  add_subdirectory(src/foamCoupling)
  add_subdirectory(apps)
endif()
add_subdirectory(bench)

if(SNAPFOAM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
