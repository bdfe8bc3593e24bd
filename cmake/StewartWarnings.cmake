# Warnings are set per target, never globally (see docs: PX4 avoids global flags).
function(stewart_warnings target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wnon-virtual-dtor -Wold-style-cast
    -Wcast-align -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion)
  if(STEWART_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
