# snapfoamFoamCoupling: the OpenFOAM side of snapfoam (dictionary input, and later the
# force/shape exchange with the reduced shell). OpenFOAM coding style (.H/.C).
# SPDX-License-Identifier: GPL-3.0-or-later
#
# Each subfolder holds class/function pairs; their folders are on the include path, so
# code includes "dictionaryReading.H" by bare name, as OpenFOAM code does.
file(GLOB SNAPFOAM_FOAM_COUPLING_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*/*.C)
set(SNAPFOAM_FOAM_COUPLING_DIRS)
foreach(source IN LISTS SNAPFOAM_FOAM_COUPLING_SOURCES)
  get_filename_component(dir ${source} DIRECTORY)
  list(APPEND SNAPFOAM_FOAM_COUPLING_DIRS ${dir})
endforeach()
list(REMOVE_DUPLICATES SNAPFOAM_FOAM_COUPLING_DIRS)

# Shared, as OpenFOAM libraries are, so that a function object or solver library built
# later can link it and be loaded with dlopen.
add_library(snapfoamFoamCoupling SHARED ${SNAPFOAM_FOAM_COUPLING_SOURCES})
add_library(snapfoam::foamCoupling ALIAS snapfoamFoamCoupling)
target_include_directories(snapfoamFoamCoupling PUBLIC ${SNAPFOAM_FOAM_COUPLING_DIRS})
target_link_libraries(snapfoamFoamCoupling PUBLIC OpenFOAM::OpenFOAM snapfoam::shell)
# shellForces writes result.json with nlohmann::json (Debian's nlohmann-json3-dev).
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(snapfoamFoamCoupling PRIVATE nlohmann_json::nlohmann_json)
# shellForces (a function object loaded by the solvers) needs finiteVolume.
target_link_libraries(snapfoamFoamCoupling PUBLIC OpenFOAM::finiteVolume)
# shellMeshMotion moves the sheet through a dynamicFvMesh and checks the moved mesh
# with snappyHexMesh's quality limits (motionSmoother, in dynamicMesh).
target_link_libraries(snapfoamFoamCoupling PUBLIC OpenFOAM::dynamicFvMesh OpenFOAM::dynamicMesh)
# OpenFOAM's own warning set (wmake c++WARN); OpenFOAM headers are system headers here.
target_compile_options(snapfoamFoamCoupling PRIVATE
  -Wall -Wextra -Wold-style-cast -Wnon-virtual-dtor -Wno-unused-parameter
  -Wno-invalid-offsetof -Wno-attributes -Wno-unknown-pragmas
  $<$<BOOL:${SNAPFOAM_WERROR}>:-Werror>)
