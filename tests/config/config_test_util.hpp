// Helpers for the config tests: the shipped reference file's text, line edits
// that also return the 1-based line they touched (so expected line numbers
// come from the file itself, not from constants), and error-list matchers.
#pragma once

#include <fstream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

namespace stewart::config::test {

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::string reference_text() { return read_text(STEWART_REFERENCE_CONFIG); }

inline std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

inline std::string join_lines(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

// 1-based number of the only line that starts with `prefix`; 0 (and a test
// failure) if there is none or more than one.
inline int line_of(const std::string& text, std::string_view prefix) {
  const auto lines = split_lines(text);
  int found = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (std::string_view(lines[i]).starts_with(prefix)) {
      EXPECT_EQ(found, 0) << "more than one line starts with " << prefix;
      found = static_cast<int>(i + 1);
    }
  }
  EXPECT_NE(found, 0) << "no line starts with " << prefix;
  return found;
}

// Replaces the line starting with `prefix` by `replacement` (which may hold
// several lines, or be empty to delete it). Returns the edited line's number.
inline int replace_line(std::string& text, std::string_view prefix, std::string_view replacement) {
  const int n = line_of(text, prefix);
  if (n == 0) return 0;
  auto lines = split_lines(text);
  lines[static_cast<std::size_t>(n - 1)] = std::string(replacement);
  text = join_lines(lines);
  return n;
}

// Replaces the first line starting with `prefix` below the line starting
// with `header` (for keys that occur in several tables).
inline int replace_line_after(std::string& text, std::string_view header, std::string_view prefix,
                              std::string_view replacement) {
  const int h = line_of(text, header);
  auto lines = split_lines(text);
  for (std::size_t i = static_cast<std::size_t>(h); h != 0 && i < lines.size(); ++i) {
    if (std::string_view(lines[i]).starts_with(prefix)) {
      lines[i] = std::string(replacement);
      text = join_lines(lines);
      return static_cast<int>(i + 1);
    }
  }
  ADD_FAILURE() << "no line starts with " << prefix << " below " << header;
  return 0;
}

// Inserts `line` after the line starting with `prefix`; returns the new line's number.
inline int insert_after(std::string& text, std::string_view prefix, std::string_view line) {
  const int n = line_of(text, prefix);
  if (n == 0) return 0;
  auto lines = split_lines(text);
  lines.insert(lines.begin() + n, std::string(line));
  text = join_lines(lines);
  return n + 1;
}

inline std::string all(const std::vector<std::string>& errors) {
  std::string s;
  for (const auto& e : errors) s += "  " + e + "\n";
  return s;
}

// The error that starts with exactly `source:line: key: `, or "" (and a test
// failure listing every error) if none does.
inline std::string find_error(const std::vector<std::string>& errors, const std::string& source, int line,
                              const std::string& key) {
  const std::string prefix = source + ":" + std::to_string(line) + ": " + key + ": ";
  for (const auto& e : errors) {
    if (e.starts_with(prefix)) return e;
  }
  ADD_FAILURE() << "no error starts with \"" << prefix << "\"; errors:\n" << all(errors);
  return {};
}

}  // namespace stewart::config::test
