# Warnings are set per target, never globally (as PX4 does). -Wnull-dereference is
# left out: GCC 12 reports false positives inside libstdc++ (std::string, filesystem).
function(stewart_warnings target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wnon-virtual-dtor -Wold-style-cast
    -Wcast-align -Woverloaded-virtual -Wdouble-promotion)
  if(STEWART_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
