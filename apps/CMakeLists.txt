# snapfoam's OpenFOAM applications: one folder per executable, named like it.
# SPDX-License-Identifier: GPL-3.0-or-later
#
# apps/<name>/<name>.C (plus any other .C of the folder) becomes build/apps/<name>, linked
# to OpenFOAM::finiteVolume and snapfoam::foamCoupling; the folder is on its include path
# (for createFields.H and the like, as wmake does). An app that needs more puts a
# CMakeLists.txt in its folder with one call, e.g.
#
#   snapfoam_add_foam_app(shellEquilibria LINK snapfoam::shell OpenFOAM::forces)
#
# snapfoam::shell is the reduced-shell library (Eigen, CGAL, NLopt); the OpenFOAM-side
# helpers live in Foam::shellCoupling, so snapfoam::shell stays unambiguous next to
# `using namespace Foam;`.

set(SNAPFOAM_APPS_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# snapfoam_add_foam_app(<name> [LINK <targets>...])
function(snapfoam_add_foam_app name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "LINK")
  set(dir ${SNAPFOAM_APPS_DIR}/${name})
  file(GLOB sources CONFIGURE_DEPENDS ${dir}/*.C)
  if(NOT EXISTS ${dir}/${name}.C)
    message(FATAL_ERROR "snapfoam_add_foam_app(${name}): no ${dir}/${name}.C")
  endif()
  add_executable(${name} ${sources})
  target_include_directories(${name} PRIVATE ${dir})
  target_link_libraries(${name} PRIVATE OpenFOAM::finiteVolume snapfoam::foamCoupling ${arg_LINK})
  target_compile_options(${name} PRIVATE -Wall -Wextra -Wno-unused-parameter
                                         $<$<BOOL:${SNAPFOAM_WERROR}>:-Werror>)
  # All apps side by side in build/apps/, whichever folder declared them.
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/apps)
endfunction()

file(GLOB SNAPFOAM_APP_FOLDERS CONFIGURE_DEPENDS LIST_DIRECTORIES true
  RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT SNAPFOAM_APP_FOLDERS)
foreach(app IN LISTS SNAPFOAM_APP_FOLDERS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${app}/CMakeLists.txt)
    # Not build/apps/<app>: that is where the executable goes.
    add_subdirectory(${app} ${CMAKE_CURRENT_BINARY_DIR}/${app}.dir)
  elseif(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${app}/${app}.C)
    snapfoam_add_foam_app(${app})
  endif()
endforeach()
