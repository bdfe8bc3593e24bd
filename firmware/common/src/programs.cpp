#include "stewart/common/programs.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace stewart {

bool on_path(const char* program) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  for (const char* at = path;;) {
    const char* colon = std::strchr(at, ':');
    const int n = static_cast<int>(colon != nullptr ? colon - at : static_cast<long>(std::strlen(at)));
    char full[4096];
    // An empty entry is the current directory.
    const int w = n == 0 ? std::snprintf(full, sizeof full, "./%s", program)
                         : std::snprintf(full, sizeof full, "%.*s/%s", n, at, program);
    if (w > 0 && static_cast<std::size_t>(w) < sizeof full && access(full, X_OK) == 0) return true;
    if (colon == nullptr) return false;
    at = colon + 1;
  }
}

}  // namespace stewart
