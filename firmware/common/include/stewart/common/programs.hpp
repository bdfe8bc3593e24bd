// Whether a program is on PATH (e.g. gnuplot, for the figures the tools
// draw when it is installed and skip, saying so, when it is not).
#pragma once

namespace stewart {

bool on_path(const char* program);

}  // namespace stewart
