# Builds each layering probe (tests/layering/CMakeLists.txt) and checks that it fails on its
# forbidden include, the compiler saying that header is not found.
#   cmake -DBUILD_DIR=DIR -DPROBES=name|target|header,... -P check_probes.cmake
string(REPLACE "," ";" probes "${PROBES}")
list(LENGTH probes count)
if(count EQUAL 0)
  message(FATAL_ERROR "no probes given")
endif()
foreach(probe IN LISTS probes)
  string(REPLACE "|" ";" fields "${probe}")
  list(GET fields 0 name)
  list(GET fields 1 target)
  list(GET fields 2 header)
  execute_process(COMMAND ${CMAKE_COMMAND} --build ${BUILD_DIR} --target ${name}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(rc EQUAL 0)
    message(FATAL_ERROR "${target} reaches ${header}: ${name} compiled")
  endif()
  string(REPLACE "." "\\." pattern "${header}")
  # GCC: "fatal error: H: No such file or directory"; Clang: "fatal error: 'H' file not found".
  string(REGEX MATCH "fatal error: '?${pattern}'?(: No such file or directory| file not found)"
         found "${out}")
  if(found STREQUAL "")
    message(FATAL_ERROR "${name} (${target}) failed, but not on ${header}:\n${out}")
  endif()
  message(STATUS "${target} cannot include ${header}: ${found}")
endforeach()
message(STATUS "${count} forbidden includes refused")
