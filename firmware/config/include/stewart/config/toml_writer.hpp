// Writes TOML that the reader (stewart/config/reader.hpp) reads back to the
// same values: every describe() of a configuration section uses it, so a
// resolved configuration prints as a complete, loadable file.
#pragma once

#include <string>
#include <string_view>

#include <Eigen/Core>

namespace stewart::config {

// Shortest exact form; a large whole number gets an exponent, since TOML
// would read a long digit string as an integer that may not fit 64 bits.
std::string toml_number(double v);
// A basic string, quoted and escaped.
std::string toml_string(std::string_view s);
inline std::string toml_bool(bool b) { return b ? "true" : "false"; }
template <typename V>
std::string toml_array(const V& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + toml_number(v(i));
  return s + "]";
}

class TomlWriter {
 public:
  // "[name]", after a blank line unless it is the first line written.
  void table(std::string_view name);
  void kv(std::string_view key, std::string_view value);
  void comment(std::string_view text);
  const std::string& text() const noexcept { return text_; }
  std::string take() { return std::move(text_); }

 private:
  std::string text_;
};

}  // namespace stewart::config
