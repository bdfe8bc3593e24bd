// A configuration table declared once, as a list of its keys: each key's
// name, the member of the section's struct it sets, what it accepts, its unit
// and a line of help. The list drives the reading (range checks and
// `file:line: key: message` errors, through reader.hpp), describe() (every
// value written back) and the check that the shipped stewartd.toml documents
// each key with its unit and its default (tests/runtime_config). Checks
// between keys stay in the section's reader, after read_keys().
//
// Start-up code only.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "stewart/config/reader.hpp"
#include "stewart/config/toml_writer.hpp"

namespace stewart::config {

// Six numbers, one per pose axis (X, Y, Z, alpha, beta, gamma) or per leg.
using Six = Eigen::Matrix<double, 6, 1>;
// Three numbers: a vector or the principal moments of a body.
using Three = Eigen::Matrix<double, 3, 1>;

template <typename S>
struct Key {
  const char* name;
  std::variant<double S::*, bool S::*, int S::*, std::uint16_t S::*, std::uint32_t S::*, std::uint64_t S::*, std::string S::*,
               Six S::*, Three S::*>
      member;
  Range range = Range::any();      // a number's accepted values (each of six)
  std::int64_t min = 0, max = 0;   // an integer's
  const char* unit = "";           // as the documentation writes it: "[m/s]"; "" for none
  const char* help = "";
  // A number whose default follows other tables (the documentation says
  // "derived" and how): absent, a double is NaN after read_keys() and the
  // section's reader fills it in; an integer keeps the value the reader set
  // before read_keys().
  bool derived = false;
  // Six numbers: one number is accepted for all six too.
  bool one_for_all = false;
  // The key must be given (a number, array or string; there is no default).
  bool required = false;
};

template <typename S>
bool read_keys(const Table& t, S& s, std::span<const Key<S>> keys);
template <typename S>
void describe_keys(TomlWriter& o, const S& s, std::span<const Key<S>> keys);

// What the documentation check needs of a key, whatever its section's type:
// the documentation line of the key must name its unit and what it accepts,
// and the value it shows must be the default the code runs with.
struct KeyDoc {
  const char* table;
  const char* name;
  const char* unit;
  std::string accepted;  // "integer in [1, 99]", "> 0"; "" for a flag or a string
  // The default of the section's struct as describe() writes it ("name =
  // value"); "" for a required key, which has none.
  std::string default_line;
  bool derived = false;  // its default follows other tables (Key::derived)
  // A value as a file writes it ("0.010", "1.0" for six numbers), read
  // through the key's line of the list and written back as describe() would
  // ("name = 0.01"), so that it compares with default_line; the reader's
  // errors when the key refuses it.
  std::function<std::string(std::string_view value, bool& ok)> read_back;
};

// `defaults`: the section's struct as the code builds it.
template <typename S>
void add_docs(std::vector<KeyDoc>& out, const char* table, std::span<const Key<S>> keys, const S& defaults = S{}) {
  for (const Key<S>& k : keys) {
    const std::span<const Key<S>> one(&k, 1);
    std::string accepted = std::visit(
        [&](auto m) -> std::string {
          using T = std::remove_reference_t<decltype(std::declval<S&>().*m)>;
          if constexpr (std::is_same_v<T, double> || std::is_same_v<T, Six> || std::is_same_v<T, Three>)
            return k.range.describe();
          else if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, std::string>) return "";
          else if (k.max == std::numeric_limits<std::int64_t>::max()) return "integer >= " + std::to_string(k.min);
          else return "integer in [" + std::to_string(k.min) + ", " + std::to_string(k.max) + "]";
        },
        k.member);
    std::string default_line;
    if (!k.required) {
      TomlWriter o;
      describe_keys<S>(o, defaults, one);
      default_line = o.take();
      default_line.pop_back();  // the newline
    }
    // The key is copied: a list given as a temporary span stays usable.
    auto read_back = [key = k, defaults](std::string_view value, bool& ok) {
      ConfigErrors errors;
      const Document doc = Document::parse(std::string(key.name) + " = " + std::string(value) + "\n", "value", errors);
      S s = defaults;
      read_keys<S>(doc.root(), s, std::span<const Key<S>>(&key, 1));
      ok = errors.empty();
      if (!ok) {
        std::string why = errors.text();
        why.pop_back();  // the newline
        return why;
      }
      TomlWriter o;
      describe_keys<S>(o, s, std::span<const Key<S>>(&key, 1));
      std::string line = o.take();
      line.pop_back();
      return line;
    };
    out.push_back({table, k.name, k.unit, std::move(accepted), std::move(default_line), k.derived, std::move(read_back)});
  }
}

// Reads every key of the list from `t` into `s`; an absent key keeps the
// member's value (its default), an absent required key is an error. Returns
// false when a required key is missing or wrong (every error is reported to
// the document either way).
template <typename S>
bool read_keys(const Table& t, S& s, std::span<const Key<S>> keys) {
  bool required_ok = true;
  for (const Key<S>& k : keys) {
    std::visit(
        [&](auto m) {
          using T = std::remove_reference_t<decltype(s.*m)>;
          if constexpr (std::is_same_v<T, Six> || std::is_same_v<T, Three>) {
            constexpr auto n = static_cast<std::size_t>(T::RowsAtCompileTime);
            const bool read = k.required || t.has(k.name);
            const auto v = k.one_for_all && !k.required ? t.optional_scalar_or_array(k.name, n, k.range)
                           : read                        ? t.required_array(k.name, n, k.range)
                                                         : (t.accept({k.name}), std::nullopt);
            if (v) s.*m = Eigen::Map<const T>(v->data());
            else if (k.required) required_ok = false;
          } else if (k.required && (std::is_same_v<T, double> || std::is_same_v<T, std::string>)) {
            // (a flag or an integer is never required: it always has a default)
            if constexpr (std::is_same_v<T, double>) {
              const auto v = t.required_double(k.name, k.range);
              if (v) s.*m = *v;
              required_ok = required_ok && v.has_value();
            } else if constexpr (std::is_same_v<T, std::string>) {
              const auto v = t.required_string(k.name);
              if (v) s.*m = *v;
              required_ok = required_ok && v.has_value();
            }
          } else if constexpr (std::is_same_v<T, double>) {
            s.*m = t.optional_double(k.name, k.derived ? std::numeric_limits<double>::quiet_NaN() : s.*m, k.range);
          } else if constexpr (std::is_same_v<T, bool>) {
            s.*m = t.optional_bool(k.name, s.*m);
          } else if constexpr (std::is_same_v<T, std::string>) {
            s.*m = t.optional_string(k.name, s.*m);
          } else {
            s.*m = static_cast<T>(t.optional_int(k.name, static_cast<std::int64_t>(s.*m), k.min, k.max));
          }
        },
        k.member);
  }
  return required_ok;
}

// The numbers of `s` that the list would refuse (not finite or out of
// range), for a section built in code: one "prefix.key: message" each
// ("prefix.key[i]" for an entry of an array).
template <typename S>
void check_keys(const S& s, std::span<const Key<S>> keys, const std::string& prefix, std::vector<std::string>& out) {
  for (const Key<S>& k : keys) {
    const auto bad = [&](double v, const std::string& where) {
      if (std::isfinite(v) && k.range.contains(v)) return false;
      out.push_back(prefix + "." + k.name + where + ": must be a finite number " + k.range.describe() + ", got " +
                    format_number(v));
      return true;
    };
    std::visit(
        [&](auto m) {
          using T = std::remove_cvref_t<decltype(s.*m)>;
          if constexpr (std::is_same_v<T, double>) {
            bad(s.*m, "");
          } else if constexpr (std::is_same_v<T, Six> || std::is_same_v<T, Three>) {
            for (Eigen::Index i = 0; i < (s.*m).size(); ++i) bad((s.*m)(i), "[" + std::to_string(i) + "]");
          }
        },
        k.member);
  }
}

// Writes every key of the list with the value `s` has.
template <typename S>
void describe_keys(TomlWriter& o, const S& s, std::span<const Key<S>> keys) {
  for (const Key<S>& k : keys) {
    std::visit(
        [&](auto m) {
          using T = std::remove_cvref_t<decltype(s.*m)>;
          if constexpr (std::is_same_v<T, double>) {
            o.kv(k.name, toml_number(s.*m));
          } else if constexpr (std::is_same_v<T, Six> || std::is_same_v<T, Three>) {
            o.kv(k.name, toml_array(s.*m));
          } else if constexpr (std::is_same_v<T, bool>) {
            o.kv(k.name, toml_bool(s.*m));
          } else if constexpr (std::is_same_v<T, std::string>) {
            o.kv(k.name, toml_string(s.*m));
          } else {
            o.kv(k.name, std::to_string(s.*m));
          }
        },
        k.member);
  }
}

}  // namespace stewart::config
