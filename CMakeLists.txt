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
