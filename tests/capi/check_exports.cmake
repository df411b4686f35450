# Fails unless every dynamic symbol that LIBRARY defines starts with illum_:
# nothing of the C++ core or the standard library leaks out of libillum.so.
# Usage: cmake -DNM=<nm> -DLIBRARY=<path> -P check_exports.cmake
execute_process(COMMAND ${NM} -D --defined-only ${LIBRARY}
  OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "nm failed on ${LIBRARY}: ${err}")
endif()
string(REPLACE "\n" ";" lines "${out}")
set(count 0)
set(bad "")
foreach(line ${lines})
  # "<address> <type> <name>"
  if(line MATCHES "^[0-9a-fA-F]+ [A-Za-z] ([^ ]+)$")
    set(name ${CMAKE_MATCH_1})
    # Version-node markers (type A, e.g. "LIBILLUM") are not code or data.
    if(line MATCHES " A ")
      continue()
    endif()
    if(NOT name MATCHES "^illum_")
      list(APPEND bad ${name})
    endif()
    math(EXPR count "${count} + 1")
  endif()
endforeach()
if(bad)
  list(JOIN bad "\n  " text)
  message(FATAL_ERROR "libillum.so exports symbols outside the C ABI:\n  ${text}")
endif()
if(count LESS 30)
  message(FATAL_ERROR "libillum.so exports only ${count} illum_ symbols; expected the whole of illum.h")
endif()
message(STATUS "libillum.so exports ${count} symbols, all illum_*")
