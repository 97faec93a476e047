# Runs a command and checks its exit status and its output (stdout and stderr together).
# SPDX-License-Identifier: GPL-3.0-or-later
#
#   cmake -DEXPECT=success|failure -DMATCH=<regex> -P expectOutput.cmake -- <command> <args>...
#
# ctest's PASS_REGULAR_EXPRESSION ignores the exit status, and WILL_FAIL ignores the output;
# a reader that must fail *with a message naming the key* needs both.
#
#   cmake -DREQUIRE_TOOLS=<group> -P expectOutput.cmake -- <tool>=<path found>...
#
# The tools a group of tests needs (find_program results at configure time): fails with
# "<tool> not found" for each one missing, so that a missing tool is a failed test, not a
# silently smaller test suite.
set(command)
set(after_separator FALSE)
foreach(i RANGE 1 ${CMAKE_ARGC})
  if(i EQUAL CMAKE_ARGC)
    break()
  endif()
  if(after_separator)
    list(APPEND command "${CMAKE_ARGV${i}}")
  elseif(CMAKE_ARGV${i} STREQUAL "--")
    set(after_separator TRUE)
  endif()
endforeach()
if(NOT command)
  message(FATAL_ERROR "expectOutput.cmake: no command after --")
endif()

if(DEFINED REQUIRE_TOOLS)
  set(missing)
  foreach(pair IN LISTS command)
    string(REGEX REPLACE "=.*" "" tool "${pair}")
    string(REGEX REPLACE "^[^=]*=" "" path "${pair}")
    if(path STREQUAL "" OR path MATCHES "NOTFOUND$" OR NOT EXISTS "${path}")
      list(APPEND missing "${tool}")
      message("${tool} not found")
    else()
      message("${tool}: ${path}")
    endif()
  endforeach()
  if(missing)
    string(REPLACE ";" ", " missing "${missing}")
    message(FATAL_ERROR "${REQUIRE_TOOLS} tests: ${missing} not found (on PATH when CMake "
      "configured the build; install Debian's openfoam / python3 and re-run cmake)")
  endif()
  return()
endif()

execute_process(COMMAND ${command} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE out)
message("${out}")

if(EXPECT STREQUAL "failure")
  if(status EQUAL 0)
    message(FATAL_ERROR "expected a failure, the command succeeded")
  endif()
elseif(NOT status EQUAL 0)
  message(FATAL_ERROR "expected success, the command ended with '${status}'")
endif()
if(DEFINED MATCH AND NOT out MATCHES "${MATCH}")
  message(FATAL_ERROR "output does not match '${MATCH}'")
endif()
