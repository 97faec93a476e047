# A copy of the snappyShell case with mirrorY no (the whole shell), for the test that
# shellSurface -halfY refuses to contradict it (tests/foamCoupling/snappyShell.cmake).
# SPDX-License-Identifier: GPL-3.0-or-later
#
#   cmake -DSOURCE=<case> -DTARGET=<copy> -P wholeCase.cmake
file(REMOVE_RECURSE ${TARGET})
file(COPY ${SOURCE}/ DESTINATION ${TARGET})
set(props ${TARGET}/constant/shellProperties)
file(READ ${props} text)
string(REGEX REPLACE "mirrorY[ ]+yes;" "mirrorY          no;" changed "${text}")
if(changed STREQUAL text)
  message(FATAL_ERROR "wholeCase.cmake: no 'mirrorY yes;' in ${props}")
endif()
file(WRITE ${props} "${changed}")
