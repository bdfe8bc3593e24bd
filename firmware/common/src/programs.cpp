#include "stewart/common/programs.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <system_error>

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

std::string default_config_file(const char* installed_name) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path bin = exe.parent_path();
  if (!ec && fs::equivalent(bin, STEWART_BUILD_BIN_DIR, ec) && !ec) return STEWART_SOURCE_CONFIG;
  const fs::path prefix = ec || bin.empty() ? fs::path("/usr") : bin.parent_path();
  // /usr/bin/x reads /etc (as DESTDIR/usr/bin/x reads DESTDIR/etc); any
  // other prefix its own etc (install_files.cmake's layout).
  const fs::path etc = prefix.filename() == "usr" ? prefix.parent_path() / "etc" : prefix / "etc";
  return (etc / "stewart" / installed_name).string();
}

std::string default_config_help(const char* installed_name) {
  return std::string(" [default: /etc/stewart/") + installed_name +
         " (installed under /usr; PREFIX/etc/stewart/ under another prefix); from a build tree: the source tree's "
         "firmware/config/stewartd.toml]";
}

}  // namespace stewart
