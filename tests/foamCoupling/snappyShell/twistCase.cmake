# A copy of the snappyShell case (mirrorY yes) whose kinematics gains a twist term
# t x^2 y / 2, odd in y, for the tests that a half case refuses an asymmetric state
# and accepts a symmetric one (tests/foamCoupling/snappyShell.cmake).
# SPDX-License-Identifier: GPL-3.0-or-later
#
#   cmake -DSOURCE=<case> -DTARGET=<copy> -P twistCase.cmake
file(REMOVE_RECURSE ${TARGET})
file(COPY ${SOURCE}/ DESTINATION ${TARGET})
set(props ${TARGET}/constant/shellProperties)
file(READ ${props} text)
string(REGEX REPLACE "(q4 { xPower 2; yPower 2; coefficient 0.5; })"
       "\\1\n    t  { xPower 2; yPower 1; coefficient 0.5; }" changed "${text}")
if(changed STREQUAL text)
  message(FATAL_ERROR "twistCase.cmake: no q4 term to add the twist after in ${props}")
endif()
file(WRITE ${props} "${changed}")
