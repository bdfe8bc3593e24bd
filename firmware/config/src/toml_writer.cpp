#include "stewart/config/toml_writer.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

#include "stewart/config/reader.hpp"

namespace stewart::config {

std::string toml_number(double v) {
  std::string s = format_number(v);
  if (s.find_first_not_of("-0123456789") == std::string::npos && std::fabs(v) >= 1e15) {
    char buf[64];
    const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific);
    s.assign(buf, res.ptr);
  }
  return s;
}

std::string toml_string(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", u);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

void TomlWriter::table(std::string_view name) {
  text_ += text_.empty() ? "[" : "\n[";
  text_ += name;
  text_ += "]\n";
}

void TomlWriter::kv(std::string_view key, std::string_view value) {
  text_ += key;
  text_ += " = ";
  text_ += value;
  text_ += '\n';
}

void TomlWriter::comment(std::string_view text) {
  text_ += "# ";
  text_ += text;
  text_ += '\n';
}

}  // namespace stewart::config
