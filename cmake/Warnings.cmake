# Warning set for the project's own targets (never for generated code).
function(auvsim_warnings target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion
    -Wold-style-cast -Wnon-virtual-dtor)
  if(AUVSIM_WERROR)
    # GCC 12's -O3 flow warnings fire inside libstdc++ on correct code (e.g. GCC PR 105329,
    # -Wrestrict in std::string): kept visible, not fatal.
    target_compile_options(${target} PRIVATE -Werror -Wno-error=restrict
                           -Wno-error=stringop-overflow -Wno-error=array-bounds
                           -Wno-error=maybe-uninitialized)
  endif()
endfunction()
