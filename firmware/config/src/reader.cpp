// The TOML reader behind stewart/config/reader.hpp: the only translation unit
// that includes toml++, so the rest of the project does not pay its compile
// time. Every getter records the key it asked for (present or not), which is
// how report_unknown_keys() knows what the loaders accept.
#include "stewart/config/reader.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <fstream>
#include <limits>
#include <set>
#include <span>
#include <sstream>

// toml++ 3.3.0 guards its parser's invariants with TOML_ASSERT_ASSUME: an
// assert() in a debug build, an optimiser assumption (undefined behaviour
// when violated) under NDEBUG. The fuzzer found inputs that violate three of
// them; text_problem() below reports those with their line before toml++
// sees the text. For any other, each check throws here instead, and
// Document::parse reports a syntax error without a line: never undefined
// behaviour, never an abort. The parser propagates exceptions (its own
// parse_error is one), so its state unwinds cleanly.
namespace stewart::config::detail {
struct TomlInternalCheck {
  const char* expression;
};
[[noreturn]] inline void toml_internal_check_failed(const char* expression) { throw TomlInternalCheck{expression}; }
}  // namespace stewart::config::detail
#ifdef NDEBUG
#define STEWART_READER_HAD_NDEBUG 1
#undef NDEBUG
#endif
#define TOML_ASSERT(expr) ((expr) ? static_cast<void>(0) : ::stewart::config::detail::toml_internal_check_failed(#expr))
#include <toml++/toml.h>
#ifdef STEWART_READER_HAD_NDEBUG
#define NDEBUG 1
#undef STEWART_READER_HAD_NDEBUG
#endif

namespace stewart::config {

namespace {

// Appends `part` with its control characters spelled out, so that a value
// quoted in a message (a path "a\nb" from a TOML escape, a quoted key, the
// character toml++ saw) can never break an error across lines.
void append_one_line(std::string& out, std::string_view part) {
  static constexpr char kHex[] = "0123456789abcdef";
  for (const char ch : part) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '\n') out += "\\n";
    else if (ch == '\r') out += "\\r";
    else if (ch == '\t') out += "\\t";
    else if (u < 0x20 || u == 0x7f) {
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 0xf];
    } else {
      out += ch;
    }
  }
}

}  // namespace

void ConfigErrors::add(std::string_view source, int line, std::string_view key, std::string_view message) {
  std::string s;
  append_one_line(s, source);
  if (line > 0) {
    s += ':';
    s += std::to_string(line);
  }
  s += ": ";
  if (!key.empty()) {
    append_one_line(s, key);
    s += ": ";
  }
  append_one_line(s, message);
  lines_.push_back(std::move(s));
  line_numbers_.push_back(line);
}

void ConfigErrors::sort_by_line() {
  std::vector<std::size_t> order(lines_.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [this](std::size_t a, std::size_t b) { return line_numbers_[a] < line_numbers_[b]; });
  std::vector<std::string> lines;
  std::vector<int> numbers;
  for (std::size_t i : order) {
    lines.push_back(std::move(lines_[i]));
    numbers.push_back(line_numbers_[i]);
  }
  lines_ = std::move(lines);
  line_numbers_ = std::move(numbers);
}

std::string ConfigErrors::text() const {
  std::string out;
  for (const auto& l : lines_) {
    out += l;
    out += '\n';
  }
  return out;
}

std::string format_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

bool Range::contains(double v) const noexcept {
  if (min && (min_open ? !(v > *min) : !(v >= *min))) return false;
  if (max && (max_open ? !(v < *max) : !(v <= *max))) return false;
  return true;
}

std::string Range::describe() const {
  if (min && max) {
    return std::string("in ") + (min_open ? "(" : "[") + format_number(*min) + ", " + format_number(*max) +
           (max_open ? ")" : "]");
  }
  if (min) return std::string(min_open ? "> " : ">= ") + format_number(*min);
  if (max) return std::string(max_open ? "< " : "<= ") + format_number(*max);
  return {};
}

namespace {

// "a number > 0", "a number": the accepted-value phrase of messages.
std::string number_phrase(const Range& r) {
  const std::string d = r.describe();
  return d.empty() ? std::string("a finite number") : "a finite number " + d;
}

std::string quote(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  out += '"';
  return out;
}

// What was found, for "got ..." in messages.
std::string describe_node(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "string " + quote(n.as_string()->get());
    case toml::node_type::integer:
      return "integer " + std::to_string(n.as_integer()->get());
    case toml::node_type::floating_point:
      return format_number(n.as_floating_point()->get());
    case toml::node_type::boolean:
      return std::string("boolean ") + (n.as_boolean()->get() ? "true" : "false");
    case toml::node_type::array:
      return "an array of " + std::to_string(n.as_array()->size()) + " elements";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

int node_line(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

}  // namespace

struct TableEntry {
  const toml::table* node = nullptr;  // nullptr: absent from the file
  int parent = -1;
  std::string key;   // key in the parent
  std::string path;  // dotted, from the root
  int line = 1;
  std::set<std::string, std::less<>> used;
};

struct DocumentImpl {
  std::string source;
  ConfigErrors* errors = nullptr;
  bool ok = false;
  toml::table root;
  std::vector<TableEntry> tables;  // [0] is the root

  void report(int line, std::string_view key, std::string_view message) const {
    errors->add(source, line, key, message);
  }

  // The value node of `key` in table `t`, marking the key as known.
  const toml::node* lookup(int t, std::string_view key) {
    TableEntry& e = tables[static_cast<std::size_t>(t)];
    e.used.emplace(key);
    if (e.node == nullptr) return nullptr;
    return e.node->get(key);
  }

  std::string key_path(int t, std::string_view key) const {
    const std::string& p = tables[static_cast<std::size_t>(t)].path;
    return p.empty() ? std::string(key) : p + "." + std::string(key);
  }

  int table_line(int t) const { return tables[static_cast<std::size_t>(t)].line; }
  bool present(int t) const { return tables[static_cast<std::size_t>(t)].node != nullptr; }
};

namespace {

// Checks one number node against a range; reports under `key` (a full path).
std::optional<double> read_number(DocumentImpl& d, const toml::node& n, const std::string& key,
                                  const Range& range) {
  double v = 0.0;
  if (const auto* f = n.as_floating_point()) {
    v = f->get();
  } else if (const auto* i = n.as_integer()) {
    v = static_cast<double>(i->get());
  } else {
    d.report(node_line(n), key, "expected " + number_phrase(range) + ", got " + describe_node(n));
    return std::nullopt;
  }
  if (!std::isfinite(v)) {
    d.report(node_line(n), key, "must be " + number_phrase(range) + ", got " + format_number(v));
    return std::nullopt;
  }
  if (!range.contains(v)) {
    d.report(node_line(n), key, "must be " + range.describe() + ", got " + format_number(v));
    return std::nullopt;
  }
  return v;
}

std::optional<std::vector<double>> read_array(DocumentImpl& d, const toml::node& n, const std::string& key,
                                              std::size_t count, const Range& range) {
  const auto* a = n.as_array();
  const std::string want = "an array of " + std::to_string(count) + " numbers" +
                           (range.describe().empty() ? std::string() : " " + range.describe());
  if (a == nullptr) {
    d.report(node_line(n), key, "expected " + want + ", got " + describe_node(n));
    return std::nullopt;
  }
  if (a->size() != count) {
    d.report(node_line(n), key, "expected " + want + ", got " + describe_node(n));
    return std::nullopt;
  }
  std::vector<double> out(count);
  bool ok = true;
  for (std::size_t i = 0; i < count; ++i) {
    const auto v = read_number(d, *a->get(i), key + "[" + std::to_string(i) + "]", range);
    if (v) {
      out[i] = *v;
    } else {
      ok = false;
    }
  }
  if (!ok) return std::nullopt;
  return out;
}

std::string allowed_phrase(std::span<const std::string_view> allowed) {
  if (allowed.size() == 0) return "a string";
  std::string s = "one of ";
  bool first = true;
  for (auto a : allowed) {
    if (!first) s += ", ";
    s += quote(a);
    first = false;
  }
  return s;
}

std::optional<std::string> read_string(DocumentImpl& d, const toml::node& n, const std::string& key,
                                       std::span<const std::string_view> allowed) {
  const auto* s = n.as_string();
  if (s == nullptr) {
    d.report(node_line(n), key, "expected " + allowed_phrase(allowed) + ", got " + describe_node(n));
    return std::nullopt;
  }
  if (allowed.size() != 0 && std::find(allowed.begin(), allowed.end(), std::string_view(s->get())) == allowed.end()) {
    d.report(node_line(n), key, "must be " + allowed_phrase(allowed) + ", got " + quote(s->get()));
    return std::nullopt;
  }
  return s->get();
}

std::optional<std::int64_t> read_int(DocumentImpl& d, const toml::node& n, const std::string& key,
                                     std::int64_t min, std::int64_t max) {
  const std::string want = "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  const auto* i = n.as_integer();
  if (i == nullptr) {
    d.report(node_line(n), key, "expected " + want + ", got " + describe_node(n));
    return std::nullopt;
  }
  if (i->get() < min || i->get() > max) {
    d.report(node_line(n), key, "must be " + want + ", got " + std::to_string(i->get()));
    return std::nullopt;
  }
  return i->get();
}

const std::string kEmpty;

}  // namespace

// ---------------------------------------------------------------- Table

bool Table::present() const noexcept { return doc_ != nullptr && doc_->present(index_); }

const std::string& Table::path() const {
  return doc_ == nullptr ? kEmpty : doc_->tables[static_cast<std::size_t>(index_)].path;
}

std::string Table::key_path(std::string_view key) const {
  return doc_ == nullptr ? std::string(key) : doc_->key_path(index_, key);
}

int Table::line() const { return doc_ == nullptr ? 1 : doc_->table_line(index_); }

int Table::line_of(std::string_view key) const {
  if (!present()) return line();
  const toml::node* n = doc_->tables[static_cast<std::size_t>(index_)].node->get(key);
  return n == nullptr ? line() : node_line(*n);
}

bool Table::has(std::string_view key) const {
  return present() && doc_->tables[static_cast<std::size_t>(index_)].node->contains(key);
}

std::vector<std::string> Table::keys() const {
  std::vector<std::string> out;
  if (!present()) return out;
  for (auto&& [k, v] : *doc_->tables[static_cast<std::size_t>(index_)].node) out.emplace_back(k.str());
  return out;
}

namespace {

Table open_table(DocumentImpl* d, int parent, std::string_view key, bool required, auto make) {
  for (std::size_t i = 0; i < d->tables.size(); ++i) {
    if (d->tables[i].parent == parent && d->tables[i].key == key) return make(static_cast<int>(i));
  }
  const toml::node* n = d->lookup(parent, key);
  TableEntry e;
  e.parent = parent;
  e.key = std::string(key);
  e.path = d->key_path(parent, key);
  e.line = d->table_line(parent);
  if (n != nullptr) {
    if (const auto* t = n->as_table()) {
      e.node = t;
      e.line = std::max(1, node_line(*t));
    } else {
      d->report(node_line(*n), e.path, "expected a table, got " + describe_node(*n));
    }
  } else if (required && d->present(parent)) {
    d->report(d->table_line(parent), e.path, "missing table [" + e.path + "]");
  }
  d->tables.push_back(std::move(e));
  return make(static_cast<int>(d->tables.size() - 1));
}

}  // namespace

Table Table::required_table(std::string_view key) const {
  if (doc_ == nullptr) return {};
  return open_table(doc_, index_, key, true, [this](int i) { return Table(doc_, i); });
}

Table Table::optional_table(std::string_view key) const {
  if (doc_ == nullptr) return {};
  return open_table(doc_, index_, key, false, [this](int i) { return Table(doc_, i); });
}

std::optional<double> Table::required_double(std::string_view key, const Range& range) const {
  if (doc_ == nullptr) return std::nullopt;
  const toml::node* n = doc_->lookup(index_, key);
  if (n == nullptr) {
    if (present()) doc_->report(line(), key_path(key), "missing; expected " + number_phrase(range));
    return std::nullopt;
  }
  return read_number(*doc_, *n, key_path(key), range);
}

double Table::optional_double(std::string_view key, double fallback, const Range& range) const {
  if (doc_ == nullptr) return fallback;
  const toml::node* n = doc_->lookup(index_, key);
  if (n == nullptr) return fallback;
  return read_number(*doc_, *n, key_path(key), range).value_or(fallback);
}

std::optional<std::int64_t> Table::required_int(std::string_view key, std::int64_t min, std::int64_t max) const {
  if (doc_ == nullptr) return std::nullopt;
  const toml::node* n = doc_->lookup(index_, key);
  if (n == nullptr) {
    if (present()) {
      doc_->report(line(), key_path(key),
                   "missing; expected an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
    }
    return std::nullopt;
  }
  return read_int(*doc_, *n, key_path(key), min, max);
}

std::int64_t Table::optional_int(std::string_view key, std::int64_t fallback, std::int64_t min,
                                 std::int64_t max) const {
  if (doc_ == nullptr) return fallback;
  const toml::node* n = doc_->lookup(index_, key);
  if (n == nullptr) return fallback;
  return read_int(*doc_, *n, key_path(key), min, max).value_or(fallback);
}

std::optional<bool> Table::required_bool(std::string_view key) const {
  if (doc_ == nullptr) return std::nullopt;
  const toml::node* n = doc_->lookup(index_, key);
  if (n == nullptr) {
    if (present()) doc_->report(line(), key_path(key), "missing; expected true or false");
    return std::nullopt;
  }
  if (const auto* b = n->as_boolean()) return b->get();
  doc_->report(node_line(*n), key_path(key), "expected true or false, got " + describe_node(*n));
  return std::nullopt;
}

bool Table::optional_bool(std::string_view key, bool fallback) const {
  if (doc_ == nullptr) return fallback;
  const toml::node* n = doc_->lookup(index_, key);
  if (n == nullptr) return fallback;
  if (const auto* b = n->as_boolean()) return b->get();
  doc_->report(node_line(*n), key_path(key), "expected true or false, got " + describe_node(*n));
  return fallback;
}

std::optional<std::string> Table::required_string(std::string_view key, std::span<const std::string_view> allowed) const {
  if (doc_ == nullptr) return std::nullopt;
  const toml::node* n = doc_->lookup(index_, key);
  if (n == nullptr) {
    if (present()) doc_->report(line(), key_path(key), "missing; expected " + allowed_phrase(allowed));
    return std::nullopt;
  }
  return read_string(*doc_, *n, key_path(key), allowed);
}

std::string Table::optional_string(std::string_view key, std::string_view fallback,
                                   std::span<const std::string_view> allowed) const {
  if (doc_ == nullptr) return std::string(fallback);
  const toml::node* n = doc_->lookup(index_, key);
  if (n == nullptr) return std::string(fallback);
  return read_string(*doc_, *n, key_path(key), allowed).value_or(std::string(fallback));
}

std::optional<std::vector<double>> Table::required_array(std::string_view key, std::size_t n,
                                                         const Range& range) const {
  if (doc_ == nullptr) return std::nullopt;
  const toml::node* node = doc_->lookup(index_, key);
  if (node == nullptr) {
    if (present()) {
      doc_->report(line(), key_path(key),
                   "missing; expected an array of " + std::to_string(n) + " numbers" +
                       (range.describe().empty() ? std::string() : " " + range.describe()));
    }
    return std::nullopt;
  }
  return read_array(*doc_, *node, key_path(key), n, range);
}

std::optional<std::vector<std::string>> Table::optional_string_or_array(std::string_view key, std::size_t n,
                                                                       std::span<const std::string_view> allowed) const {
  if (doc_ == nullptr) return std::nullopt;
  const toml::node* node = doc_->lookup(index_, key);
  if (node == nullptr) return std::nullopt;
  if (const auto* a = node->as_array()) {
    if (a->size() != n) {
      doc_->report(node_line(*node), key_path(key),
                   "expected " + allowed_phrase(allowed) + " or an array of " + std::to_string(n) + " of them, got " +
                       describe_node(*node));
      return std::nullopt;
    }
    std::vector<std::string> out(n);
    bool ok = true;
    for (std::size_t i = 0; i < n; ++i) {
      const auto v = read_string(*doc_, *a->get(i), key_path(key) + "[" + std::to_string(i) + "]", allowed);
      if (v) out[i] = *v;
      ok = ok && v.has_value();
    }
    if (!ok) return std::nullopt;
    return out;
  }
  const auto v = read_string(*doc_, *node, key_path(key), allowed);
  if (!v) return std::nullopt;
  return std::vector<std::string>(n, *v);
}

std::optional<std::vector<std::string>> Table::optional_string_list(std::string_view key, std::size_t max_n,
                                                                   std::span<const std::string_view> allowed) const {
  if (doc_ == nullptr) return std::nullopt;
  const toml::node* node = doc_->lookup(index_, key);
  if (node == nullptr) return std::nullopt;
  if (const auto* a = node->as_array()) {
    if (a->empty() || a->size() > max_n) {
      doc_->report(node_line(*node), key_path(key),
                   "expected " + allowed_phrase(allowed) + " or an array of 1 to " + std::to_string(max_n) +
                       " distinct ones, got " + describe_node(*node));
      return std::nullopt;
    }
    std::vector<std::string> out;
    bool ok = true;
    for (std::size_t i = 0; i < a->size(); ++i) {
      const std::string at = key_path(key) + "[" + std::to_string(i) + "]";
      const auto v = read_string(*doc_, *a->get(i), at, allowed);
      if (v && std::find(out.begin(), out.end(), *v) != out.end()) {
        doc_->report(node_line(*a->get(i)), at, "\"" + *v + "\" is listed twice");
        ok = false;
      } else if (v) {
        out.push_back(*v);
      }
      ok = ok && v.has_value();
    }
    if (!ok) return std::nullopt;
    return out;
  }
  const auto v = read_string(*doc_, *node, key_path(key), allowed);
  if (!v) return std::nullopt;
  return std::vector<std::string>{*v};
}

std::optional<std::vector<double>> Table::optional_scalar_or_array(std::string_view key, std::size_t n,
                                                                   const Range& range) const {
  if (doc_ == nullptr) return std::nullopt;
  const toml::node* node = doc_->lookup(index_, key);
  if (node == nullptr) return std::nullopt;
  if (node->is_array()) return read_array(*doc_, *node, key_path(key), n, range);
  if (node->is_number()) {
    const auto v = read_number(*doc_, *node, key_path(key), range);
    if (!v) return std::nullopt;
    return std::vector<double>(n, *v);
  }
  doc_->report(node_line(*node), key_path(key),
               "expected " + number_phrase(range) + " or an array of " + std::to_string(n) + " of them, got " +
                   describe_node(*node));
  return std::nullopt;
}

std::optional<std::vector<std::vector<double>>> Table::required_matrix(std::string_view key, std::size_t rows,
                                                                       std::size_t cols,
                                                                       const Range& range) const {
  if (doc_ == nullptr) return std::nullopt;
  const std::string want =
      "an array of " + std::to_string(rows) + " arrays of " + std::to_string(cols) + " numbers";
  const toml::node* node = doc_->lookup(index_, key);
  if (node == nullptr) {
    if (present()) doc_->report(line(), key_path(key), "missing; expected " + want);
    return std::nullopt;
  }
  const auto* a = node->as_array();
  if (a == nullptr || a->size() != rows) {
    doc_->report(node_line(*node), key_path(key), "expected " + want + ", got " + describe_node(*node));
    return std::nullopt;
  }
  std::vector<std::vector<double>> out(rows);
  bool ok = true;
  for (std::size_t r = 0; r < rows; ++r) {
    auto row = read_array(*doc_, *a->get(r), key_path(key) + "[" + std::to_string(r) + "]", cols, range);
    if (row) {
      out[r] = std::move(*row);
    } else {
      ok = false;
    }
  }
  if (!ok) return std::nullopt;
  return out;
}

void Table::accept(std::initializer_list<std::string_view> keys) const {
  if (doc_ == nullptr) return;
  for (auto k : keys) doc_->tables[static_cast<std::size_t>(index_)].used.emplace(k);
}

void Table::error(std::string_view key, std::string_view message) const {
  if (doc_ == nullptr) return;
  if (key.empty()) {
    doc_->report(line(), path(), message);
    return;
  }
  doc_->report(line_of(key), key_path(key), message);
}

// ---------------------------------------------------------------- Document

Document::Document(std::unique_ptr<DocumentImpl> impl) : impl_(std::move(impl)) {}
Document::Document(Document&&) noexcept = default;
Document& Document::operator=(Document&&) noexcept = default;
Document::~Document() = default;

namespace {

// Three inputs on which Debian 12's toml++ 3.3.0 reaches an internal check
// (undefined behaviour in a release build, see the top of this file) instead
// of a parse error, all found by tests/fuzz/fuzz_config.cpp, are reported
// here, with their line, before toml++ sees the text:
//   - a table header whose key starts with neither a bare-key character nor
//     a quote (`[=a]`, `[[!a]]`, `[@host]`; fixed upstream, PR #301);
//   - a non-ASCII character outside strings and comments (its whitespace
//     table has no case for U+00A1..U+0499, e.g. a stray 'é' or 'α' after a
//     value). TOML allows non-ASCII only in strings and comments anyway;
//   - a '}' where an array expects a value or its ']' (`a = [1, }`).
// A small lexer tracks strings (basic, literal, and both multi-line forms),
// comments and the nesting of arrays and inline tables; a '[' first on a
// line outside any of them starts a table header.
struct TextProblem {
  int line = 0;
  int column = 0;
  std::string message;
};

bool key_start(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-' || c == '"' ||
         c == '\'' || c == ']';
}

std::string shown(char c) {
  const auto u = static_cast<unsigned char>(c);
  char buf[16];
  if (u >= 0x21 && u < 0x7f)
    std::snprintf(buf, sizeof buf, "'%c'", c);
  else
    std::snprintf(buf, sizeof buf, "byte 0x%02x", u);
  return buf;
}

bool text_problem(std::string_view t, TextProblem& p) {
  enum class In { kCode, kComment, kBasic, kLiteral, kMlBasic, kMlLiteral } in = In::kCode;
  int line = 1;
  std::size_t line_start = 0;
  bool at_line_start = true;  // only blanks so far on this line (outside strings)
  bool in_header = false;     // between a header's '[' and the end of its line
  std::string nesting;        // open '[' (arrays) and '{' (inline tables) of values
  auto triple = [&](std::size_t i, char q) { return i + 2 < t.size() && t[i] == q && t[i + 1] == q && t[i + 2] == q; };
  for (std::size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    if (c == '\n') {
      ++line;
      line_start = i + 1;
      if (in == In::kComment) in = In::kCode;
      if (in == In::kCode) at_line_start = true;
      in_header = false;
      continue;
    }
    switch (in) {
      case In::kComment: break;
      case In::kBasic:
        if (c == '\\') ++i;
        else if (c == '"') in = In::kCode;
        break;
      case In::kLiteral:
        if (c == '\'') in = In::kCode;
        break;
      case In::kMlBasic:
        if (c == '\\') {
          ++i;
        } else if (triple(i, '"')) {
          in = In::kCode;
          i += 2;
        }
        break;
      case In::kMlLiteral:
        if (triple(i, '\'')) {
          in = In::kCode;
          i += 2;
        }
        break;
      case In::kCode:
        if (c == ' ' || c == '\t' || c == '\r') break;
        if (at_line_start && c == '[' && nesting.empty()) {
          in_header = true;
          std::size_t j = i + 1;
          while (j < t.size() && (t[j] == ' ' || t[j] == '\t')) ++j;
          if (j < t.size() && t[j] == '[') ++j;
          while (j < t.size() && (t[j] == ' ' || t[j] == '\t')) ++j;
          if (j < t.size() && !key_start(t[j])) {
            p = {line, static_cast<int>(j - line_start) + 1,
                 "a table header must start with a key (a letter, digit, '_', '-' or a quote), got " + shown(t[j])};
            return true;
          }
        }
        at_line_start = false;
        if (static_cast<unsigned char>(c) >= 0x80) {
          p = {line, static_cast<int>(i - line_start) + 1,
               "a non-ASCII character outside a string or comment (" + shown(c) + "); TOML allows them only there"};
          return true;
        }
        if (!in_header && (c == '[' || c == '{')) {
          nesting.push_back(c);
        } else if (!in_header && c == ']' && !nesting.empty() && nesting.back() == '[') {
          nesting.pop_back();
        } else if (!in_header && c == '}' && !nesting.empty()) {
          if (nesting.back() == '[') {
            p = {line, static_cast<int>(i - line_start) + 1, "a '}' inside an array, where a value or the array's ']' belongs"};
            return true;
          }
          nesting.pop_back();
        }
        if (c == '#') {
          in = In::kComment;
        } else if (triple(i, '"')) {
          in = In::kMlBasic;
          i += 2;
        } else if (triple(i, '\'')) {
          in = In::kMlLiteral;
          i += 2;
        } else if (c == '"') {
          in = In::kBasic;
        } else if (c == '\'') {
          in = In::kLiteral;
        }
        break;
    }
  }
  return false;
}

}  // namespace

Document Document::parse(std::string_view text, std::string source_name, ConfigErrors& errors) {
  auto impl = std::make_unique<DocumentImpl>();
  impl->source = std::move(source_name);
  impl->errors = &errors;
  if (TextProblem p; text_problem(text, p)) {
    errors.add(impl->source, p.line, "syntax error", p.message + " (column " + std::to_string(p.column) + ")");
    TableEntry root;
    root.line = 1;
    impl->tables.push_back(std::move(root));
    return Document(std::move(impl));
  }
  try {
    impl->root = toml::parse(text, std::string_view(impl->source));
    impl->ok = true;
  } catch (const toml::parse_error& e) {
    // toml++ quotes the character it saw, which may be a line break:
    // ConfigErrors::add spells it out.
    std::string message(e.description());
    message += " (column " + std::to_string(e.source().begin.column) + ")";
    errors.add(impl->source, std::max(1, static_cast<int>(e.source().begin.line)), "syntax error", message);
  } catch (const detail::TomlInternalCheck& e) {
    errors.add(impl->source, 0, "syntax error",
               std::string("the TOML parser (toml++ 3.3.0) gave up on this text at its internal check `") + e.expression +
                   "`; look for an unbalanced bracket, brace or quote");
  }
  TableEntry root;
  root.node = impl->ok ? &impl->root : nullptr;
  root.line = 1;
  impl->tables.push_back(std::move(root));
  return Document(std::move(impl));
}

Document Document::load(const std::string& path, ConfigErrors& errors) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    auto impl = std::make_unique<DocumentImpl>();
    impl->source = path;
    impl->errors = &errors;
    impl->tables.emplace_back();
    errors.add(path, 0, "", std::string("cannot open the file: ") + std::strerror(err));
    return Document(std::move(impl));
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse(text.str(), path, errors);
}

bool Document::ok() const noexcept { return impl_->ok; }
const std::string& Document::source() const { return impl_->source; }
Table Document::root() const { return Table(impl_.get(), 0); }
ConfigErrors& Document::errors() const { return *impl_->errors; }

void Document::report_unknown_keys(bool include_root) const {
  for (std::size_t i = include_root ? 0 : 1; i < impl_->tables.size(); ++i) {
    const TableEntry& e = impl_->tables[i];
    if (e.node == nullptr) continue;
    for (auto&& [k, v] : *e.node) {
      if (e.used.contains(k.str())) continue;
      std::string accepted;
      for (const auto& u : e.used) accepted += (accepted.empty() ? "" : ", ") + u;
      const std::string where = e.path.empty() ? std::string("at the top level") : "in [" + e.path + "]";
      impl_->report(std::max(1, static_cast<int>(k.source().begin.line)), impl_->key_path(static_cast<int>(i), k.str()),
                    "unknown key " + where + "; accepted: " + (accepted.empty() ? "none" : accepted));
    }
  }
}

}  // namespace stewart::config
