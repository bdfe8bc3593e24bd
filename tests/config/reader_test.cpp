// The shared TOML reader: each getter's accepted values and the exact message
// of each way a value can be wrong, on small inline documents.
#include "stewart/config/reader.hpp"

#include <limits>

#include <gtest/gtest.h>

#include "config_test_util.hpp"

namespace stewart::config {
namespace {

struct Parsed {
  ConfigErrors errors;
  Document doc;
  explicit Parsed(std::string_view text) : doc(Document::parse(text, "t.toml", errors)) {}
};

// A table header whose key starts with a character no key starts with is a
// precise syntax error (toml++ 3.3.0 itself would assert on it: found by
// tests/fuzz/fuzz_config.cpp); arrays of arrays on their own lines still parse.
TEST(Reader, TableHeaderWithABadKeyStartIsASyntaxError) {
  for (const char* text : {"a = 1\n[@host]\nb = 2\n", "a = 1\n[[!a]]\n", "a = 1\n  [ =x]\n"}) {
    ConfigErrors errors;
    const Document doc = Document::parse(text, "bad.toml", errors);
    EXPECT_FALSE(doc.ok()) << text;
    ASSERT_EQ(errors.size(), 1u) << text;
    EXPECT_EQ(errors.lines()[0].rfind("bad.toml:2: syntax error: a table header must start with a key", 0), 0u) << errors.lines()[0];
  }
  {
    ConfigErrors errors;
    const Document doc = Document::parse("# \xce\xb1 in a comment\ns = \"\xce\xb1\"\nm = [1, 2\xce\xb1]\n", "u.toml", errors);
    EXPECT_FALSE(doc.ok());
    ASSERT_EQ(errors.size(), 1u);
    EXPECT_EQ(errors.lines()[0], "u.toml:3: syntax error: a non-ASCII character outside a string or comment (byte 0xce); TOML allows them only there (column 10)");
  }
  ConfigErrors errors;
  const Document doc = Document::parse("s = \"\"\"\n[@ not a header]\n\"\"\"\nm = [\n  [1.0, -2.0],\n  [-0.5, 3],\n  [\"a\", 'b'],\n]\n[t]\nx = 1\n", "ok.toml", errors);
  EXPECT_TRUE(doc.ok()) << errors.text();
}

// A '}' where an array expects a value is reported with its line (toml++
// 3.3.0 would reach an internal check on it: found by fuzz_config); braces
// and brackets nested the right way round, over several lines, still parse.
TEST(Reader, BraceInsideAnArrayIsASyntaxErrorWithItsLine) {
  for (const char* text : {"a = 1\nb = [1, }\n", "a = 1\nb = [\n  1,\n}]\n", "a = 1\nb = { c = [ } }\n"}) {
    ConfigErrors errors;
    const Document doc = Document::parse(text, "brace.toml", errors);
    EXPECT_FALSE(doc.ok()) << text;
    ASSERT_EQ(errors.size(), 1u) << text;
    EXPECT_NE(errors.lines()[0].find("syntax error: a '}' inside an array"), std::string::npos) << errors.lines()[0];
    EXPECT_EQ(errors.lines()[0].rfind("brace.toml:", 0), 0u) << errors.lines()[0];
  }
  ConfigErrors errors;
  const Document doc =
      Document::parse("a = [{ b = [1, 2] }, { c = \"}\" }]\nm = [\n  [1, 2],\n  [3, 4], # ] }\n]\n[t]\nx = { y = [5] }\n", "ok.toml", errors);
  EXPECT_TRUE(doc.ok()) << errors.text();
}

// A value quoted in a message may hold control characters (a TOML escape in a
// path, a quoted key): every error stays on one line, the characters spelled
// out (found by tests/fuzz/fuzz_config.cpp in CI: `platform_file = "x\ny"`).
TEST(Reader, ControlCharactersInQuotedValuesAndKeysStayOnOneLine) {
  Parsed p("\"k\\ney\" = \"a\\nb\\tc\\u0001d\"\n");
  ASSERT_TRUE(p.doc.ok()) << p.errors.text();
  const Table root = p.doc.root();
  root.error("k\ney", "cannot open " + root.optional_string("k\ney", ""));
  ASSERT_EQ(p.errors.size(), 1u);
  EXPECT_EQ(p.errors.lines()[0], "t.toml:1: k\\ney: cannot open a\\nb\\tc\\x01d");
}

TEST(Reader, RangeDescriptionsAndMembership) {
  EXPECT_EQ(Range::positive().describe(), "> 0");
  EXPECT_EQ(Range::non_negative().describe(), ">= 0");
  EXPECT_EQ(Range::left_open(0, 1).describe(), "in (0, 1]");
  EXPECT_EQ(Range::closed(-1.5, 2).describe(), "in [-1.5, 2]");
  EXPECT_EQ(Range::any().describe(), "");
  EXPECT_FALSE(Range::positive().contains(0.0));
  EXPECT_TRUE(Range::non_negative().contains(0.0));
  EXPECT_TRUE(Range::left_open(0, 1).contains(1.0));
  EXPECT_FALSE(Range::open(0, 1).contains(1.0));
}

TEST(Reader, FormatNumberReadsBackExactly) {
  EXPECT_EQ(format_number(3.0), "3");
  EXPECT_EQ(format_number(-0.25), "-0.25");
  EXPECT_EQ(format_number(std::numeric_limits<double>::infinity()), "inf");
  const double v = 0.1 + 0.2;
  EXPECT_EQ(std::stod(format_number(v)), v);
}

TEST(Reader, DoublesAcceptIntegersAndReportEachProblem) {
  Parsed p("[a]\nx = 2\ny = 1.5\nz = nan\nw = -inf\nv = 'text'\nu = -1\n");
  const Table a = p.doc.root().required_table("a");
  EXPECT_EQ(a.required_double("x"), 2.0);
  EXPECT_EQ(a.required_double("y", Range::positive()), 1.5);
  EXPECT_FALSE(a.required_double("z"));
  EXPECT_FALSE(a.required_double("w", Range::positive()));
  EXPECT_FALSE(a.required_double("v"));
  EXPECT_EQ(a.optional_double("u", 7.0, Range::non_negative()), 7.0);  // error, keeps the fallback
  EXPECT_EQ(a.optional_double("absent", 7.0), 7.0);
  EXPECT_FALSE(a.required_double("missing", Range::closed(0, 1)));
  const std::vector<std::string> want = {
      "t.toml:4: a.z: must be a finite number, got nan",
      "t.toml:5: a.w: must be a finite number > 0, got -inf",
      "t.toml:6: a.v: expected a finite number, got string \"text\"",
      "t.toml:7: a.u: must be >= 0, got -1",
      "t.toml:1: a.missing: missing; expected a finite number in [0, 1]",
  };
  EXPECT_EQ(p.errors.lines(), want);
}

TEST(Reader, IntegersBoolsAndStrings) {
  Parsed p("n = 3\nf = 1.5\nbig = 40\nb = true\nnb = 1\ns = 'can'\nbad = 'tcp'\n");
  const Table r = p.doc.root();
  EXPECT_EQ(r.required_int("n", 0, 10), 3);
  EXPECT_FALSE(r.required_int("f", 0, 10));
  EXPECT_EQ(r.optional_int("big", 5, 0, 16), 5);
  EXPECT_EQ(r.required_bool("b"), true);
  EXPECT_FALSE(r.optional_bool("nb", false));
  EXPECT_EQ(r.required_string("s", {"sim", "can"}), "can");
  EXPECT_FALSE(r.required_string("bad", {"sim", "can"}));
  const std::vector<std::string> want = {
      "t.toml:2: f: expected an integer in [0, 10], got 1.5",
      "t.toml:3: big: must be an integer in [0, 16], got 40",
      "t.toml:5: nb: expected true or false, got integer 1",
      "t.toml:7: bad: must be one of \"sim\", \"can\", got \"tcp\"",
  };
  EXPECT_EQ(p.errors.lines(), want);
}

TEST(Reader, ArraysScalarOrArrayAndMatrices) {
  Parsed p(
      "v = [1, 2, 3]\n"
      "s = 0.5\n"
      "six = [1, 2, 3, 4, 5, 6]\n"
      "m = [[1, 2], [3, 4], [5, 6]]\n"
      "short = [1, 2]\n"
      "neg = [\n  1,\n  -2,\n]\n"
      "rows = [[1, 2], [3]]\n");
  const Table r = p.doc.root();
  EXPECT_EQ(r.required_array("v", 3), (std::vector<double>{1, 2, 3}));
  EXPECT_EQ(r.optional_scalar_or_array("s", 4), (std::vector<double>(4, 0.5)));
  EXPECT_EQ(r.optional_scalar_or_array("six", 6), (std::vector<double>{1, 2, 3, 4, 5, 6}));
  EXPECT_FALSE(r.optional_scalar_or_array("absent", 6));
  const auto m = r.required_matrix("m", 3, 2);
  ASSERT_TRUE(m);
  EXPECT_EQ((*m)[2][1], 6.0);
  EXPECT_FALSE(r.required_array("short", 3));
  EXPECT_FALSE(r.required_array("neg", 2, Range::non_negative()));
  EXPECT_FALSE(r.required_matrix("rows", 2, 2));
  const std::vector<std::string> want = {
      "t.toml:5: short: expected an array of 3 numbers, got an array of 2 elements",
      "t.toml:8: neg[1]: must be >= 0, got -2",  // the element's own line
      "t.toml:10: rows[1]: expected an array of 2 numbers, got an array of 1 elements",
  };
  EXPECT_EQ(p.errors.lines(), want);
}

TEST(Reader, UnknownKeysInOpenedTablesButNotAtTheRootByDefault) {
  Parsed p("other = 1\n[a]\nknown = 1\ntypo = 2\n[a.sub]\nx = 1\n[a.unread]\ny = 1\n");
  const Table a = p.doc.root().required_table("a");
  a.required_double("known");
  a.required_table("sub").required_double("x");
  p.doc.report_unknown_keys(false);
  const std::vector<std::string> want = {
      "t.toml:4: a.typo: unknown key in [a]; accepted: known, sub",
      "t.toml:7: a.unread: unknown key in [a]; accepted: known, sub",
  };
  EXPECT_EQ(p.errors.lines(), want);
}

TEST(Reader, RootKeysAreCheckedWhenAsked) {
  Parsed p("other = 1\n[a]\nknown = 1\n");
  p.doc.root().required_table("a").required_double("known");
  p.doc.report_unknown_keys(true);
  ASSERT_EQ(p.errors.size(), 1u) << p.errors.text();
  EXPECT_EQ(p.errors.lines()[0], "t.toml:1: other: unknown key at the top level; accepted: a");
}

TEST(Reader, AcceptMarksKeysKnownWithoutReadingThem) {
  Parsed p("[a]\nx = 1\n");
  const Table a = p.doc.root().required_table("a");
  a.accept({"x"});
  p.doc.report_unknown_keys(false);
  EXPECT_TRUE(p.errors.empty()) << p.errors.text();
}

TEST(Reader, AbsentTablesReportOnceAndTheirGettersStaySilent) {
  Parsed p("[a]\nx = 1\n");
  const Table b = p.doc.root().required_table("b");
  EXPECT_FALSE(b.present());
  EXPECT_FALSE(b.required_double("y"));
  const Table again = p.doc.root().required_table("b");
  EXPECT_FALSE(again.present());
  const Table opt = p.doc.root().optional_table("c");
  EXPECT_EQ(opt.optional_double("z", 4.0), 4.0);
  ASSERT_EQ(p.errors.size(), 1u) << p.errors.text();
  EXPECT_EQ(p.errors.lines()[0], "t.toml:1: b: missing table [b]");
}

TEST(Reader, ValueWhereATableBelongsIsATypeError) {
  Parsed p("a = 3\n");
  EXPECT_FALSE(p.doc.root().required_table("a").present());
  ASSERT_EQ(p.errors.size(), 1u);
  EXPECT_EQ(p.errors.lines()[0], "t.toml:1: a: expected a table, got integer 3");
}

TEST(Reader, SyntaxErrorsCarryTheLine) {
  Parsed p("a = 1\nb = [1, 2\n\nc = 3\n");
  EXPECT_FALSE(p.doc.ok());
  ASSERT_EQ(p.errors.size(), 1u);
  EXPECT_TRUE(p.errors.lines()[0].starts_with("t.toml:4: syntax error: ")) << p.errors.text();
  EXPECT_FALSE(p.doc.root().required_table("a").present());
  EXPECT_EQ(p.errors.size(), 1u);  // reads on a failed document add nothing
}

TEST(Reader, DuplicateKeyIsASyntaxErrorAtTheSecondDefinition) {
  Parsed p("[a]\nx = 1\nx = 2\n");
  ASSERT_EQ(p.errors.size(), 1u);
  EXPECT_TRUE(p.errors.lines()[0].starts_with("t.toml:3: syntax error: ")) << p.errors.text();
}

TEST(Reader, InlineTablesWork) {
  Parsed p("a = { x = 1.0, y = 2 }\n");
  const Table a = p.doc.root().required_table("a");
  EXPECT_EQ(a.required_double("x"), 1.0);
  EXPECT_FALSE(a.required_double("z"));
  EXPECT_EQ(p.errors.lines().at(0), "t.toml:1: a.z: missing; expected a finite number");
}

}  // namespace
}  // namespace stewart::config
