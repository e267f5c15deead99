# Warning set for the project's own targets (never for generated code).
function(auvsim_warnings target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion
    -Wold-style-cast -Wnon-virtual-dtor)
  if(AUVSIM_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
