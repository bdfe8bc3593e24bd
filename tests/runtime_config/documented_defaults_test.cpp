// The defaults the shipped files write are the code's: stewartd.toml and
// platforms/reference.toml say that every key they show, set or commented
// out, has its default; stewartd-can.toml shows the [can] defaults it leaves
// commented out. Each value is read through the key's own line of its list
// (KeyDoc::read_back) and compared with what describe() writes for the
// section's struct as the code builds it (KeyDoc::default_line): a default
// changed in the code or in a file alone fails here. A key whose default
// follows other tables (Key::derived) is left out and its documentation says
// "derived"; the value it shows is the struct's, the one of the file's own
// [loop] and [controller] (1 kHz, one cycle of delay).
#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../config/config_test_util.hpp"
#include "key_docs.hpp"
#include "stewart/config/section.hpp"
#include "stewart/runtime/config_loader.hpp"
#include "stewart/sim/config_loader.hpp"
#if defined(STEWART_WITH_CAN)
#include "stewart/drives/can_config.hpp"
#endif

namespace stewart::runtime {
namespace {

using config::test::read_text;

// Keys a file shows with an example, having no default to show.
const std::set<std::string> kNoDefault = {
    // Required when "string" is not the first protocol, refused when it is.
    "host.string.port",
};

struct Checked {
  int keys = 0;       // values compared
  std::string wrong;  // one line per mismatch
};

// `set_too`: the file's set keys are defaults too (not only its commented-out ones).
Checked check_defaults(const std::string& name, const std::string& file, const std::vector<config::KeyDoc>& docs,
                       bool set_too) {
  Checked r;
  for (const config::KeyDoc& k : docs) {
    const std::string key = std::string(k.table) + "." + k.name;
    const test::DocLine d = test::documenting_line(file, k.table, k.name);
    if (d.line.empty() || (!d.commented && !set_too) || k.default_line.empty() || kNoDefault.count(key) != 0) continue;
    const std::string at = "\n  " + name + ":" + std::to_string(d.number) + ": [" + k.table + "] " + k.name + ": ";
    if (k.derived) {
      if (d.text.find("derived") == std::string::npos) r.wrong += at + "its default follows other tables; the file must say \"derived\"";
      if (!d.commented) r.wrong += at + "set, but its default is derived: leave it out (commented) so that it follows";
    }
    bool ok = false;
    const std::string shown = k.read_back(d.value, ok);
    ++r.keys;
    if (!ok) r.wrong += at + "the value shown, " + d.value + ", is refused: " + shown;
    else if (shown != k.default_line) r.wrong += at + "shows `" + shown + "`, the code's default is `" + k.default_line + "`";
  }
  return r;
}

TEST(DocumentedDefaults, StewartdTomlShowsTheCodesDefaults) {
  const std::string dir = STEWART_CONFIG_DIR;
  std::vector<config::KeyDoc> docs = runtime::documented_keys();
#if defined(STEWART_WITH_CAN)
  // Its [can] block, commented out, names the CAN backend's defaults too.
  for (config::KeyDoc& k : drives::documented_can_keys()) docs.push_back(std::move(k));
#endif
  const Checked r = check_defaults("stewartd.toml", read_text(dir + "/stewartd.toml"), docs, true);
  // [loop] 1, [realtime] 6, [limits] 6, [watchdog] 15, [motion] 4, [controller] 5,
  // [controller.tuning] 6, [log] 2, [host] 11, [host.string] 1, [washout] 12; and
  // the [can] block's 10 and [can.drive]'s 6.
#if defined(STEWART_WITH_CAN)
  EXPECT_GE(r.keys, 85);
#else
  EXPECT_GE(r.keys, 69);
#endif
  EXPECT_TRUE(r.wrong.empty()) << "stewartd.toml shows values that are not the code's defaults:" << r.wrong;
}

TEST(DocumentedDefaults, TheReferencePlatformFileShowsTheSimDefaults) {
  const std::string dir = STEWART_CONFIG_DIR;
  const Checked r = check_defaults("platforms/reference.toml", read_text(dir + "/platforms/reference.toml"),
                                   sim::documented_keys(), true);
  EXPECT_GE(r.keys, 16);  // every [sim] key of the lists
  EXPECT_TRUE(r.wrong.empty()) << "platforms/reference.toml shows [sim] values that are not the code's defaults:" << r.wrong;
}

#if defined(STEWART_WITH_CAN)
TEST(DocumentedDefaults, StewartdCanTomlShowsTheCanDefaultsItLeavesOut) {
  const std::string dir = STEWART_CONFIG_DIR;
  const Checked r = check_defaults("stewartd-can.toml", read_text(dir + "/stewartd-can.toml"), drives::documented_can_keys(),
                                   false);
  EXPECT_GE(r.keys, 10);  // [can.drive]: the identity, brake, quick stop and homing keys
  EXPECT_TRUE(r.wrong.empty()) << "stewartd-can.toml shows commented-out values that are not the code's defaults:" << r.wrong;
}
#endif

// The check itself: a value other than the default, a derived key set or
// undocumented as derived, and a refused value are each reported.
TEST(DocumentedDefaults, TheCheckReportsEachKindOfMismatch) {
  const std::vector<config::KeyDoc> docs = runtime::documented_keys();
  const std::string file =
      "[motion]\n"
      "settle_time = 0.75           # [s] not the default\n"
      "engage_velocity = 0.1\n"
      "[watchdog]\n"
      "feedback_jump = 0.005        # set\n"
      "                             #   derived: 5 m/s x T\n"
      "# following_time = 0.1       # [s] no word of where it comes from\n"
      "[limits]\n"
      "velocity = -1.0\n"
      "acceleration = 10.0          # one number for six\n";
  const Checked r = check_defaults("f.toml", file, docs, true);
  EXPECT_EQ(r.keys, 6) << r.wrong;
  EXPECT_NE(r.wrong.find("f.toml:2: [motion] settle_time: shows `settle_time = 0.75`, the code's default is `settle_time = 0.5`"),
            std::string::npos)
      << r.wrong;
  EXPECT_NE(r.wrong.find("f.toml:5: [watchdog] feedback_jump: set, but its default is derived"), std::string::npos) << r.wrong;
  EXPECT_NE(r.wrong.find("f.toml:7: [watchdog] following_time: its default follows other tables"), std::string::npos) << r.wrong;
  EXPECT_NE(r.wrong.find("f.toml:9: [limits] velocity: the value shown, -1.0, is refused"), std::string::npos) << r.wrong;
  EXPECT_EQ(r.wrong.find("engage_velocity"), std::string::npos) << r.wrong;
  EXPECT_EQ(r.wrong.find("acceleration"), std::string::npos) << r.wrong;
  EXPECT_EQ(std::count(r.wrong.begin(), r.wrong.end(), '\n'), 4) << r.wrong;
}

}  // namespace
}  // namespace stewart::runtime
