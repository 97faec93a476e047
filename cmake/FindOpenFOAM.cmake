# FindOpenFOAM.cmake: Debian's OpenFOAM (ESI v1912) for CMake builds, without wmake.
# SPDX-License-Identifier: GPL-3.0-or-later
#
# Debian's openfoam package ships libraries (/usr/lib/lib*.so, no SONAME) but no headers
# and no wmake. The headers come from the matching source package (./Allwmake unpacks it
# with `apt-get source openfoam` into .deps/). OpenFOAM code includes headers by bare
# file name ("fvCFD.H") and expects each library's flat lnInclude/ folder on the include
# path; this module recreates those folders in the build tree.
#
# Input (cache variables):
#   OpenFOAM_SOURCE_DIR   the unpacked source tree (default: <project>/.deps/openfoam-*)
#   OpenFOAM_LIBRARY_DIR  where the installed libraries are (default: /usr/lib)
#
# Output:
#   OpenFOAM_FOUND, OpenFOAM_VERSION (e.g. 1912.200626), OpenFOAM_API (e.g. 1912)
#   OpenFOAM_<component>_FOUND for each library below
#   Imported targets OpenFOAM::<component>:
#     OpenFOAM finiteVolume meshTools fileFormats surfMesh fvOptions sampling
#     turbulenceModels incompressibleTransportModels incompressibleTurbulenceModels
#     forces fieldFunctionObjects
#   Each target carries its include folders, its library and those of the libraries its
#   headers need, so linking the most specific one is enough.
#
# Usage:
#   find_package(OpenFOAM REQUIRED [COMPONENTS forces ...])
#   target_link_libraries(myApp PRIVATE OpenFOAM::finiteVolume)

include(FindPackageHandleStandardArgs)

# Unpacked by ./Allwmake; a plain `cmake -S . -B build` finds it too.
set(OpenFOAM_SOURCE_DIR "" CACHE PATH "Unpacked OpenFOAM source tree")
if(NOT OpenFOAM_SOURCE_DIR)
  file(GLOB _openfoam_candidates LIST_DIRECTORIES true "${PROJECT_SOURCE_DIR}/.deps/openfoam-*")
  list(SORT _openfoam_candidates)
  list(POP_BACK _openfoam_candidates _openfoam_candidate)
  if(_openfoam_candidate)
    set(OpenFOAM_SOURCE_DIR "${_openfoam_candidate}" CACHE PATH "Unpacked OpenFOAM source tree" FORCE)
  endif()
endif()
set(OpenFOAM_LIBRARY_DIR "/usr/lib" CACHE PATH "Folder of the installed OpenFOAM libraries")

# The version comes from the source tree; the compile flags below must describe the
# installed binaries, so the two are compared against the installed package if dpkg knows it.
set(OpenFOAM_API "")
set(OpenFOAM_VERSION "")
if(EXISTS "${OpenFOAM_SOURCE_DIR}/META-INFO/api-info"
   AND IS_DIRECTORY "${OpenFOAM_SOURCE_DIR}/src/OpenFOAM")
  file(STRINGS "${OpenFOAM_SOURCE_DIR}/META-INFO/api-info" _openfoam_api REGEX "^api=")
  file(STRINGS "${OpenFOAM_SOURCE_DIR}/META-INFO/api-info" _openfoam_patch REGEX "^patch=")
  string(REPLACE "api=" "" OpenFOAM_API "${_openfoam_api}")
  string(REPLACE "patch=" "" _openfoam_patch "${_openfoam_patch}")
  set(OpenFOAM_VERSION "${OpenFOAM_API}.${_openfoam_patch}")
endif()
find_program(_openfoam_dpkg_query dpkg-query)
mark_as_advanced(_openfoam_dpkg_query)
if(_openfoam_dpkg_query AND OpenFOAM_VERSION)
  execute_process(
    COMMAND ${_openfoam_dpkg_query} -W -f=\${source:Version} openfoam
    OUTPUT_VARIABLE _openfoam_installed RESULT_VARIABLE _openfoam_rc ERROR_QUIET)
  if(_openfoam_rc EQUAL 0 AND NOT _openfoam_installed MATCHES "^([0-9]+:)?${OpenFOAM_VERSION}-")
    message(FATAL_ERROR "OpenFOAM source ${OpenFOAM_SOURCE_DIR} is ${OpenFOAM_VERSION} but the "
      "installed package is ${_openfoam_installed}: headers and libraries must match")
  endif()
endif()

find_library(OpenFOAM_LIBRARY NAMES OpenFOAM PATHS "${OpenFOAM_LIBRARY_DIR}" NO_DEFAULT_PATH)

set(_openfoam_hint "run ./Allwmake (installs openfoam, unpacks its source into .deps/) or pass \
-DOpenFOAM_SOURCE_DIR=<unpacked openfoam source>")
if(NOT OpenFOAM_LIBRARY OR NOT OpenFOAM_API)
  find_package_handle_standard_args(OpenFOAM
    REQUIRED_VARS OpenFOAM_LIBRARY OpenFOAM_SOURCE_DIR OpenFOAM_API
    VERSION_VAR OpenFOAM_VERSION
    REASON_FAILURE_MESSAGE "${_openfoam_hint}")
  return()
endif()

# lnInclude folders live in the build tree so that the source tree stays as unpacked.
set(_openfoam_lninclude_root "${CMAKE_BINARY_DIR}/OpenFOAM-lnInclude")

# Recreates wmakeLnInclude: one flat folder of symlinks to every source file of the library,
# .C files included, because templates are compiled from their .C through NoRepository.
# The file set of an unpacked release never changes, so a stamp naming the source folder
# makes reconfigures skip the glob entirely; a different source folder starts afresh.
function(_openfoam_lninclude subdir out_var)
  set(src "${OpenFOAM_SOURCE_DIR}/src/${subdir}")
  set(dest "${_openfoam_lninclude_root}/${subdir}/lnInclude")
  set(stamp "${dest}/.snapfoam-lnInclude")
  if(NOT IS_DIRECTORY "${src}")
    message(FATAL_ERROR "OpenFOAM: no source folder ${src}")
  endif()
  set(${out_var} "${dest}" PARENT_SCOPE)
  if(EXISTS "${stamp}")
    file(READ "${stamp}" previous)
    if(previous STREQUAL src)
      return()
    endif()
  endif()
  file(REMOVE_RECURSE "${dest}")
  file(MAKE_DIRECTORY "${dest}")
  # The same patterns as wmakeLnInclude.
  set(patterns)
  foreach(ext C H c h cc hh cxx hxx cpp hpp type)
    list(APPEND patterns "${src}/*.${ext}")
  endforeach()
  file(GLOB_RECURSE files RELATIVE "${src}" ${patterns})
  # wmakeLnInclude prunes these folders (noLink holds deliberate exclusions).
  list(FILTER files EXCLUDE REGEX "(^|/)(lnInclude|Make|config|noLink)/")
  list(SORT files)
  foreach(file IN LISTS files)
    get_filename_component(name "${file}" NAME)
    # On a duplicate name the first one wins, as with `ln -s` without -f in wmake.
    if(NOT IS_SYMLINK "${dest}/${name}")
      file(CREATE_LINK "${src}/${file}" "${dest}/${name}" SYMBOLIC)
    endif()
  endforeach()
  file(WRITE "${stamp}" "${src}")
endfunction()

# _openfoam_add(<component> [LIB <name>] [LNINCLUDE <src subdirs>] [INCLUDE <src subdirs>]
#               [DEPENDS <components>])
# LIB defaults to the component name; INCLUDE adds folders used as they are (some headers
# are included with a path, e.g. "incompressible/transportModel/transportModel.H").
function(_openfoam_add component)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "LIB" "LNINCLUDE;INCLUDE;DEPENDS")
  if(NOT arg_LIB)
    set(arg_LIB "${component}")
  endif()
  # A second find_package(OpenFOAM) finds the GLOBAL targets already there.
  if(TARGET OpenFOAM::${component})
    set(OpenFOAM_${component}_FOUND TRUE PARENT_SCOPE)
    return()
  endif()
  set(location "${OpenFOAM_LIBRARY_DIR}/lib${arg_LIB}.so")
  set(found TRUE)
  if(NOT EXISTS "${location}")
    set(found FALSE)
  endif()
  foreach(dep IN LISTS arg_DEPENDS)
    if(NOT TARGET OpenFOAM::${dep})
      set(found FALSE)
    endif()
  endforeach()
  set(OpenFOAM_${component}_FOUND ${found} PARENT_SCOPE)
  if(NOT found)
    message(STATUS "OpenFOAM: no ${component} (${location} or a dependency is missing)")
    return()
  endif()

  set(includes)
  foreach(subdir IN LISTS arg_LNINCLUDE)
    _openfoam_lninclude("${subdir}" dir)
    list(APPEND includes "${dir}")
  endforeach()
  foreach(subdir IN LISTS arg_INCLUDE)
    list(APPEND includes "${OpenFOAM_SOURCE_DIR}/src/${subdir}")
  endforeach()
  list(TRANSFORM arg_DEPENDS PREPEND "OpenFOAM::")

  # GLOBAL: apps, libraries and tests in other folders all link these.
  add_library(OpenFOAM::${component} SHARED IMPORTED GLOBAL)
  # The libraries have no SONAME, so the linker records whatever path it is given;
  # an absolute path keeps that independent of -L order and of LD_LIBRARY_PATH. glibc
  # recognises /usr/lib/x.so and a solver's x.so as one object (same file), so a
  # function object built here loads into a Debian solver without a second copy.
  set_target_properties(OpenFOAM::${component} PROPERTIES
    IMPORTED_LOCATION "${location}"
    INTERFACE_INCLUDE_DIRECTORIES "${includes}"
    INTERFACE_LINK_LIBRARIES "${arg_DEPENDS}")
endfunction()

# Mirrors each library's Make/options in the source. Include-only dependencies
# (e.g. forces headers need meshTools) are listed as DEPENDS as well: linking one more
# OpenFOAM library costs nothing and keeps the targets simple.
_openfoam_add(OpenFOAM LNINCLUDE OpenFOAM OSspecific/POSIX)
_openfoam_add(fileFormats LNINCLUDE fileFormats DEPENDS OpenFOAM)
_openfoam_add(surfMesh LNINCLUDE surfMesh DEPENDS fileFormats)
_openfoam_add(meshTools LNINCLUDE meshTools DEPENDS surfMesh fileFormats)
_openfoam_add(finiteVolume LNINCLUDE finiteVolume DEPENDS meshTools)
_openfoam_add(fvOptions LNINCLUDE fvOptions DEPENDS finiteVolume)
_openfoam_add(sampling LNINCLUDE sampling DEPENDS finiteVolume)
_openfoam_add(turbulenceModels LNINCLUDE TurbulenceModels/turbulenceModels DEPENDS finiteVolume)
# Applications include "singlePhaseTransportModel.H" (lnInclude) and the base classes
# by path relative to src/transportModels (as simpleFoam's Make/options does).
_openfoam_add(incompressibleTransportModels
  LNINCLUDE transportModels/incompressible transportModels/twoPhaseMixture
  INCLUDE transportModels
  DEPENDS finiteVolume)
_openfoam_add(incompressibleTurbulenceModels
  LNINCLUDE TurbulenceModels/incompressible
  DEPENDS turbulenceModels incompressibleTransportModels)
_openfoam_add(forces LNINCLUDE functionObjects/forces DEPENDS finiteVolume)
# Mesh motion (apps/shellSimpleFoam): dynamicFvMesh selects the motion solver at run time
# (fvMotionSolvers, loaded through dynamicMeshDict); dynamicMesh has the mesh-quality
# checks of snappyHexMesh (motionSmoother).
_openfoam_add(extrudeModel LNINCLUDE mesh/extrudeModel DEPENDS meshTools)
_openfoam_add(dynamicMesh LNINCLUDE dynamicMesh DEPENDS finiteVolume extrudeModel)
_openfoam_add(dynamicFvMesh LNINCLUDE dynamicFvMesh DEPENDS dynamicMesh)
_openfoam_add(fvMotionSolvers LIB fvMotionSolvers LNINCLUDE fvMotionSolver DEPENDS dynamicMesh)
_openfoam_add(fieldFunctionObjects LNINCLUDE functionObjects/field DEPENDS finiteVolume sampling)

# Compile and link flags of Debian's build (wmake rules linux64Gcc, WM_LABEL_SIZE=32,
# WM_PRECISION_OPTION=DP). They change the ABI (label and scalar types), so they travel
# with every target through OpenFOAM::OpenFOAM. NoRepository: templates are instantiated
# from the .C files that the headers include. No MPI headers are needed: only libPstream
# (already linked to Open MPI) sees mpi.h.
set_target_properties(OpenFOAM::OpenFOAM PROPERTIES
  INTERFACE_COMPILE_DEFINITIONS "OPENFOAM=${OpenFOAM_API};WM_DP;WM_LABEL_SIZE=32;NoRepository"
  INTERFACE_COMPILE_OPTIONS "-m64;-pthread;-ftemplate-depth-100"
  # OpenFOAM's run-time selection registers types from static constructors: a library
  # that nothing references by symbol must still be loaded, hence --no-as-needed.
  # --add-needed lets objects use symbols of the libraries' own dependencies, as wmake
  # links (e.g. the Pstream symbols reached through libOpenFOAM).
  INTERFACE_LINK_OPTIONS "-m64;-pthread;LINKER:--add-needed;LINKER:--no-as-needed")

find_package_handle_standard_args(OpenFOAM
  REQUIRED_VARS OpenFOAM_LIBRARY OpenFOAM_SOURCE_DIR OpenFOAM_API
  VERSION_VAR OpenFOAM_VERSION
  HANDLE_COMPONENTS)
