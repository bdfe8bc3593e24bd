// The one grammar of fault injection, shared by stewartd --inject and
// stewart-drive-sim --fault:
//
//   KIND@SECONDS[:LEG][:ARG][:FLAG]
//
// SECONDS >= 0; LEG 1..6 (or "all" where a kind acts on every leg; a kind
// that takes no leg has none: KIND@SECONDS[:ARG]); ARG as the kind says, its
// default when left out; FLAG one word a kind may take after its ARG. Each
// program lists its kinds (KindSpec) once; parse() checks a text against the
// list and says, on failure, which field is wrong and what is accepted.
//
// Start-up code (parsing the command line): it allocates.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace stewart::injection {

// How a kind's ARG reads.
struct ArgSpec {
  enum class Type : std::uint8_t {
    kNone,    // takes no argument
    kNumber,  // a finite number
    kWhole,   // a whole number, decimal or 0x hexadecimal
  };
  Type type = Type::kNone;
  const char* name = "ARG";  // in the usage: "CODE", "SECONDS", ...
  double fallback = 0.0;     // when it is left out
  double lo = 0.0, hi = 0.0; // accepted: lo <= x <= hi (lo < x with lo_open)
  bool lo_open = false;
  bool nonzero = false;      // and x != 0
  const char* what = "";     // the message: "<what> '<text>' <accepted>"
  const char* accepted = "";
};

struct KindSpec {
  enum class Legs : std::uint8_t {
    kNone,      // not a leg's fault (the machine's, the loop's)
    kOne,       // LEG 1..6, default 1
    kOneOrAll,  // LEG 1..6 or all, default all
  };
  const char* name;
  int id;  // the program's own value for the kind
  Legs legs = Legs::kOne;
  ArgSpec arg{};
  const char* flag = nullptr;  // an optional word after ARG (e.g. "persistent")
};

struct Parsed {
  int id = 0;
  double at = 0.0;    // [s]
  int leg = 0;        // 0-based; -1 = every leg
  double arg = 0.0;   // the ARG, or its default
  bool flag = false;  // the FLAG was given
};

// False with `why` naming the field that is wrong and what would be accepted.
bool parse(std::string_view text, std::span<const KindSpec> kinds, Parsed& out, std::string& why);

// "name, name, ..." in the list's order.
std::string kind_names(std::span<const KindSpec> kinds);
// "name@SECONDS[:LEG][:ARG]" as the kind takes it.
std::string usage(const KindSpec& kind);

}  // namespace stewart::injection
