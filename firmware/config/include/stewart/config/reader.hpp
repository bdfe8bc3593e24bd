// The project's one configuration format: TOML files read through a small
// typed layer, shared by every loader (platform, plant, controller gains,
// limits, watchdogs, CAN backend). The layer's job is precise errors: each one
// reads `file:line: dotted.key: message`, says what was found and what would be
// accepted, and all of them are collected rather than stopping at the first,
// so an operator fixes a config file in one pass.
//
// Keys a loader never reads in a table it opened are reported as unknown
// (report_unknown_keys), because a typo in a safety setting must not fall back
// to a default silently.
//
// toml++ stays inside reader.cpp (it is expensive to compile): this header
// only hands out opaque handles. Loading happens at start-up, never on the
// cyclic path, so this code allocates freely.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace stewart::config {

// Every error of one load, already formatted as `source:line: key: message`.
class ConfigErrors {
 public:
  // line <= 0 means "no line" (e.g. the file could not be read): `source: key: message`.
  void add(std::string_view source, int line, std::string_view key, std::string_view message);
  // Orders the errors by line (stable), so they read top to bottom like the file.
  void sort_by_line();
  bool empty() const noexcept { return lines_.empty(); }
  std::size_t size() const noexcept { return lines_.size(); }
  const std::vector<std::string>& lines() const noexcept { return lines_; }
  // All lines joined with '\n' (each one terminated).
  std::string text() const;

 private:
  std::vector<std::string> lines_;
  std::vector<int> line_numbers_;  // parallel to lines_, for sort_by_line
};

// An accepted interval for a number; each bound optional, open or closed.
// describe() gives the phrase used in messages, e.g. "> 0" or "in (0, 1]".
struct Range {
  std::optional<double> min;
  std::optional<double> max;
  bool min_open = false;
  bool max_open = false;

  static Range any() { return {}; }
  static Range positive() { return {0.0, std::nullopt, true, false}; }
  static Range non_negative() { return {0.0, std::nullopt, false, false}; }
  static Range at_least(double lo) { return {lo, std::nullopt, false, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range open(double lo, double hi) { return {lo, hi, true, true}; }
  // (lo, hi]
  static Range left_open(double lo, double hi) { return {lo, hi, true, false}; }

  bool contains(double v) const noexcept;
  std::string describe() const;
};

// Formats a number the way messages show it: shortest form that reads back
// exactly ("3", "-0.25", "1e+08", "nan", "inf").
std::string format_number(double v);

struct DocumentImpl;

// A handle on one TOML table of a Document. Cheap to copy; valid while its
// Document lives. A handle on a table that is absent from the file is
// "absent": its getters return nothing and report nothing (the missing table
// was reported once, when it was asked for as required).
class Table {
 public:
  Table() = default;

  bool present() const noexcept;
  // Dotted path from the root ("" for the root, "platform.bodies.platform").
  const std::string& path() const;
  // "path.key", or just "key" at the root.
  std::string key_path(std::string_view key) const;
  // Line of the table's header (or of its first key for implicit tables); 1 for the root.
  int line() const;
  // Line of `key`'s value if present, else the table's line.
  int line_of(std::string_view key) const;

  bool has(std::string_view key) const;
  // Keys present in this table, sorted by name (as toml++ keeps them; a
  // reader that wants file order sorts by line_of()).
  std::vector<std::string> keys() const;

  // Sub-tables. A required one that is missing is reported at this table's line.
  Table required_table(std::string_view key) const;
  Table optional_table(std::string_view key) const;

  // Numbers: TOML integers are accepted where a float is expected. Required
  // getters return nullopt after reporting a missing key, wrong type, non-finite
  // value or value outside `range`; optional getters return `fallback` when the
  // key is absent (and also after reporting an error, so the caller keeps going).
  std::optional<double> required_double(std::string_view key, const Range& range = Range::any()) const;
  double optional_double(std::string_view key, double fallback, const Range& range = Range::any()) const;

  std::optional<std::int64_t> required_int(std::string_view key, std::int64_t min, std::int64_t max) const;
  std::int64_t optional_int(std::string_view key, std::int64_t fallback, std::int64_t min,
                            std::int64_t max) const;

  std::optional<bool> required_bool(std::string_view key) const;
  bool optional_bool(std::string_view key, bool fallback) const;

  // A string that must be one of `allowed` (empty list: any string).
  std::optional<std::string> required_string(std::string_view key, std::span<const std::string_view> allowed) const;
  std::string optional_string(std::string_view key, std::string_view fallback,
                              std::span<const std::string_view> allowed) const;
  std::optional<std::string> required_string(std::string_view key,
                                             std::initializer_list<std::string_view> allowed = {}) const {
    return required_string(key, std::span<const std::string_view>(allowed.begin(), allowed.size()));
  }
  std::string optional_string(std::string_view key, std::string_view fallback,
                              std::initializer_list<std::string_view> allowed = {}) const {
    return optional_string(key, fallback, std::span<const std::string_view>(allowed.begin(), allowed.size()));
  }

  // An array of exactly n finite numbers, each inside `range`.
  std::optional<std::vector<double>> required_array(std::string_view key, std::size_t n,
                                                    const Range& range = Range::any()) const;
  // Either one number (used for all n entries) or an array of n numbers.
  std::optional<std::vector<double>> optional_scalar_or_array(std::string_view key, std::size_t n,
                                                              const Range& range = Range::any()) const;
  // Either one string (used for all n entries) or an array of n strings,
  // each one of `allowed`; nullopt when absent or wrong (reported).
  std::optional<std::vector<std::string>> optional_string_or_array(std::string_view key, std::size_t n,
                                                                   std::span<const std::string_view> allowed) const;
  // One string, or an array of 1..max_n distinct strings, each one of
  // `allowed`; nullopt when absent or wrong (reported).
  std::optional<std::vector<std::string>> optional_string_list(std::string_view key, std::size_t max_n,
                                                               std::span<const std::string_view> allowed) const;
  // An array of `rows` arrays of `cols` finite numbers (e.g. six [x, y, z] points).
  std::optional<std::vector<std::vector<double>>> required_matrix(std::string_view key, std::size_t rows,
                                                                  std::size_t cols,
                                                                  const Range& range = Range::any()) const;

  // Marks keys as known without reading them (e.g. the unused alternative of
  // an either/or choice that was already reported).
  void accept(std::initializer_list<std::string_view> keys) const;

  // Reports an error about `key` at its line (the table's line when absent);
  // an empty key reports about the table itself.
  void error(std::string_view key, std::string_view message) const;

 private:
  friend class Document;
  Table(DocumentImpl* doc, int index) : doc_(doc), index_(index) {}
  DocumentImpl* doc_ = nullptr;
  int index_ = -1;  // into DocumentImpl's table list; -1: absent
};

// A parsed TOML file plus the error collector every getter reports into.
class Document {
 public:
  // Parse errors are reported into `errors`; the document is then empty (its
  // root is absent) and every read returns nothing.
  static Document parse(std::string_view text, std::string source_name, ConfigErrors& errors);
  static Document load(const std::string& path, ConfigErrors& errors);

  Document(Document&&) noexcept;
  Document& operator=(Document&&) noexcept;
  ~Document();

  bool ok() const noexcept;  // parsed successfully
  const std::string& source() const;
  Table root() const;
  ConfigErrors& errors() const;

  // Reports every key that no getter read (and no accept() named) in every
  // table opened through required_table/optional_table. The root's keys are
  // checked only when `include_root` is set: top-level tables belong to
  // different loaders, so only a caller that ran all of them can judge them.
  void report_unknown_keys(bool include_root) const;

 private:
  explicit Document(std::unique_ptr<DocumentImpl> impl);
  std::unique_ptr<DocumentImpl> impl_;
};

}  // namespace stewart::config
