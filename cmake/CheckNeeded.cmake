# cmake -DREADELF=... -DEXECUTABLE=... -DFORBIDDEN=libfoo,libbar -P CheckNeeded.cmake
# Fails if EXECUTABLE needs (a DT_NEEDED entry of it names) a shared library whose name starts
# with one of FORBIDDEN.
cmake_minimum_required(VERSION 3.25)
execute_process(COMMAND ${READELF} -d ${EXECUTABLE} OUTPUT_VARIABLE dynamic
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${READELF} -d ${EXECUTABLE} failed")
endif()
string(REPLACE "," ";" forbidden "${FORBIDDEN}")
string(REGEX MATCHALL "Shared library: \\[[^]]+\\]" entries "${dynamic}")
foreach(entry IN LISTS entries)
  string(REGEX REPLACE "Shared library: \\[(.*)\\]" "\\1" lib "${entry}")
  foreach(prefix IN LISTS forbidden)
    string(FIND "${lib}" "${prefix}" at)
    if(at EQUAL 0)
      message(FATAL_ERROR "${EXECUTABLE} needs ${lib}, which it should not (${FORBIDDEN})")
    endif()
  endforeach()
endforeach()
