// Where a shipped file documents a key of a list (stewart/config/section.hpp):
// the key's line ("key = ..." or "# key = ...") in its table ("[table]" or
// "# [table]"), and the comment lines that continue it. One rule for the two
// checks that read it: units and ranges (runtime_config_test.cpp) and
// defaults (documented_defaults_test.cpp).
#pragma once

#include <regex>
#include <sstream>
#include <string>

namespace stewart::runtime::test {

struct DocLine {
  std::string line;        // "" when the file has none
  int number = 0;          // 1-based
  bool commented = false;  // "# key = value": the file leaves the key out
  std::string text;        // the line and the comment lines that continue it
  std::string value;       // what follows "=", up to the comment, trimmed
};

// What follows the first '=' of `line`, up to a '#' outside a string.
inline std::string value_of(const std::string& line) {
  const auto eq = line.find('=');
  if (eq == std::string::npos) return {};
  std::string v;
  bool quoted = false;
  for (std::size_t i = eq + 1; i < line.size(); ++i) {
    const char c = line[i];
    if (!quoted && c == '#') break;
    if (quoted && c == '\\' && i + 1 < line.size()) {
      v += c;
      v += line[++i];
      continue;
    }
    if (c == '"') quoted = !quoted;
    v += c;
  }
  v.erase(0, v.find_first_not_of(" \t"));
  v.erase(v.find_last_not_of(" \t") + 1);
  return v;
}

// The last line of `file` that documents [table] key (as the unit check has
// always taken it).
inline DocLine documenting_line(const std::string& file, const std::string& table, const std::string& key) {
  static const std::regex header(R"(^\s*#?\s*\[([A-Za-z0-9_.]+)\])");
  // "    # more" or "#            # more": a comment aligned under the one above.
  static const std::regex continuation(R"(^(\s+#|#\s{10,}#))");
  const std::regex key_line(R"(^\s*(#?)\s*)" + key + R"(\s*=)");
  std::istringstream in(file);
  std::string line, current;
  DocLine found;
  bool in_found = false;
  for (int n = 1; std::getline(in, line); ++n) {
    std::smatch m;
    if (in_found && std::regex_search(line, continuation)) {
      found.text += "\n" + line;
      continue;
    }
    in_found = false;
    if (std::regex_search(line, m, header)) current = m[1];
    if (current == table && std::regex_search(line, m, key_line)) {
      found = DocLine{line, n, m[1] == "#", line, value_of(line)};
      in_found = true;
    }
  }
  return found;
}

}  // namespace stewart::runtime::test
