// GpioLines (drivers/gpio) against the real libgpiod of the machine it runs
// on. No GPIO chip here: a chip that is not there and a file that is not a
// chip are refused with the line, the chip and the errno text, and nothing
// is held; the lines' checks (kind, the same line twice) come before any
// chip is opened. A build without libgpiod (STEWART_WITH_GPIO=OFF) refuses
// every GPIO line, saying so. Where the kernel offers gpio-sim (configfs at
// /sys/kernel/config/gpio-sim; the vcan guest's row, when its kernel has
// it) a simulated chip is made and its lines are read and driven; else that
// test is skipped with the reason.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "stewart/gpio/gpio_lines.hpp"
#include "stewart/hal/routed_digital_io.hpp"
#include "stewart/sim/plant.hpp"
#include "stewart/sim/sim_digital_io.hpp"
#include "support/alloc_counter.hpp"

namespace stewart::gpio {
namespace {

using hal::DigitalSource;

DigitalSource gpio(const std::string& chip, int line) {
  DigitalSource s;
  s.kind = DigitalSource::Kind::kGpio;
  s.chip = chip;
  s.line = line;
  return s;
}

const char* const kMissing = "gpiochip-stewart-missing";

std::string no_libgpiod(const char* what, int i, const DigitalSource& s) {
  return std::string(what) + " " + std::to_string(i) + " (" + hal::describe(s) +
         "): this build has no libgpiod (STEWART_WITH_GPIO=OFF): " + hal::describe(s) + " cannot be " +
         (std::string(what) == "output" ? "driven" : "read");
}

TEST(GpioLines, AChipThatIsNotThereIsRefusedNamingTheLineTheChipAndErrno) {
  GpioLines g;
  const std::vector<DigitalSource> in{gpio(kMissing, 3)};
  const hal::Result r = g.configure(in, {});
  ASSERT_FALSE(r.ok);
  if (!GpioLines::available()) {
    EXPECT_EQ(r.message, no_libgpiod("input", 1, in[0]));
    return;
  }
  EXPECT_EQ(r.message, std::string("input 1 (GPIO ") + kMissing + " line 3): cannot open GPIO chip \"" + kMissing + "\": " +
                           std::strerror(ENOENT) +
                           " (errno 2); no such chip (the chips this kernel offers are /dev/gpiochip*, which gpiodetect of the Debian package gpiod lists)");
  EXPECT_FALSE(g.refusal().output);
  EXPECT_EQ(g.refusal().index, 0);
  EXPECT_EQ(g.inputs(), 0);
  // By path too, and as an output (the runtime's order: its index).
  const std::vector<DigitalSource> out{gpio("/dev/gpiochip-stewart-missing", 0)};
  const hal::Result o = g.configure({}, out);
  ASSERT_FALSE(o.ok);
  EXPECT_EQ(o.message.rfind("output 1 (GPIO /dev/gpiochip-stewart-missing line 0): cannot open GPIO chip "
                            "\"/dev/gpiochip-stewart-missing\": ",
                            0),
            0u)
      << o.message;
  EXPECT_TRUE(g.refusal().output);
}

TEST(GpioLines, AFileThatIsNotAGpioChipIsRefused) {
  if (!GpioLines::available()) GTEST_SKIP() << "this build has no libgpiod (STEWART_WITH_GPIO=OFF)";
  GpioLines g;
  const std::vector<DigitalSource> in{gpio("/dev/null", 0)};
  const hal::Result r = g.configure(in, {});
  ASSERT_FALSE(r.ok);
  EXPECT_EQ(r.message, std::string("input 1 (GPIO /dev/null line 0): cannot open GPIO chip \"/dev/null\": ") + std::strerror(ENOTTY) +
                           " (errno " + std::to_string(ENOTTY) + "); it is not a GPIO chip's character device");
}

TEST(GpioLines, TheLinesAreCheckedBeforeAnyChipIsOpened) {
  if (!GpioLines::available()) GTEST_SKIP() << "this build has no libgpiod (STEWART_WITH_GPIO=OFF)";
  GpioLines g;
  DigitalSource drive;
  drive.kind = DigitalSource::Kind::kDrive;
  const std::vector<DigitalSource> not_gpio{drive};
  hal::Result r = g.configure(not_gpio, {});
  ASSERT_FALSE(r.ok);
  EXPECT_EQ(r.message, "input 1 (leg 1's digital inputs 0x60FD bit 0): not a GPIO line (the GPIO backend serves the lines "
                       "with source = \"gpio\")");
  const std::vector<DigitalSource> negative{gpio(kMissing, -1)};
  r = g.configure(negative, {});
  ASSERT_FALSE(r.ok);
  EXPECT_EQ(r.message, std::string("input 1 (GPIO ") + kMissing + " line -1): line -1 is not a line offset (0, 1, ...)");
  // The same line twice: refused before the chip (which is not there) is tried.
  GpioLines h;
  r = h.configure({}, std::vector<DigitalSource>{gpio(kMissing, 2), gpio(kMissing, 2)});
  ASSERT_FALSE(r.ok);
  EXPECT_EQ(r.message, std::string("output 2 (GPIO ") + kMissing + " line 2): the same line as output 1");
  EXPECT_TRUE(h.refusal().output);
  EXPECT_EQ(h.refusal().index, 1);
  EXPECT_EQ(h.refusal().why, "the same line as output 1");
}

TEST(GpioLines, UnconfiguredInputsReadUnknownWithoutAllocating) {
  GpioLines g;
  ASSERT_TRUE(g.configure({}, {}).ok);  // no line: nothing to open, on every build
  std::array<hal::InputLevel, 3> lv{};
  lv[1] = hal::InputLevel{true, true, 5};
  const std::array<bool, 2> levels{true, false};
  const long long before = test::allocations();
  for (int c = 0; c < 1000; ++c) {
    g.read_inputs(lv);
    g.write_outputs(levels);
  }
  EXPECT_EQ(test::allocations() - before, 0);
  for (const hal::InputLevel& l : lv) EXPECT_FALSE(l.known);
}

TEST(GpioLines, ThroughTheRouterTheRefusalHasTheRuntimesIndex) {
  sim::Plant plant{reference_platform(), sim::PlantConfig{}};
  sim::SimDigitalIo other(plant);
  GpioLines g;
  hal::RoutedDigitalIo routed(g, other);
  DigitalSource drive;
  drive.kind = DigitalSource::Kind::kDrive;
  const std::vector<DigitalSource> in{drive, drive, gpio(kMissing, 5)};
  const hal::Result r = routed.configure(in, {});
  ASSERT_FALSE(r.ok);
  const std::string want = GpioLines::available() ? std::string("input 3 (GPIO ") + kMissing + " line 5): cannot open GPIO chip"
                                                  : std::string("input 3 (GPIO ") + kMissing + " line 5): this build has no libgpiod";
  EXPECT_EQ(r.message.rfind(want, 0), 0u) << r.message;
  EXPECT_EQ(g.refusal().index, 0);  // the GPIO half's own index
}

// ---- gpio-sim: real lines, where the kernel offers them -------------------

// A gpio-sim chip of 8 lines made through configfs, removed at the end.
class SimChip {
 public:
  static constexpr const char* kConfigfs = "/sys/kernel/config/gpio-sim";
  // "" when made, else why not.
  std::string make() {
    namespace fs = std::filesystem;
    if (!fs::is_directory(kConfigfs)) {
      utsname u{};
      uname(&u);
      return std::string("no ") + kConfigfs + " on kernel " + u.release +
             " (CONFIG_GPIO_SIM off, the module gpio-sim not loaded, or configfs not mounted): no simulated GPIO chip to "
             "test against";
    }
    dir_ = std::string(kConfigfs) + "/stewart-test-" + std::to_string(getpid());
    if (mkdir(dir_.c_str(), 0755) != 0) return "mkdir " + dir_ + ": " + std::strerror(errno);
    made_dir_ = true;
    if (mkdir((dir_ + "/bank0").c_str(), 0755) != 0) return "mkdir " + dir_ + "/bank0: " + std::strerror(errno);
    made_bank_ = true;
    if (!put(dir_ + "/bank0/num_lines", "8") || !put(dir_ + "/live", "1")) return "cannot bring " + dir_ + " live";
    live_ = true;
    chip_ = get(dir_ + "/bank0/chip_name");
    device_ = get(dir_ + "/dev_name");
    if (chip_.empty() || device_.empty()) return "gpio-sim gave no chip_name/dev_name under " + dir_;
    return {};
  }
  ~SimChip() {
    if (live_) put(dir_ + "/live", "0");
    if (made_bank_) rmdir((dir_ + "/bank0").c_str());
    if (made_dir_) rmdir(dir_.c_str());
  }
  const std::string& chip() const { return chip_; }
  // The simulated wire: pull an input up or down; read what an output drives.
  bool pull(int line, bool up) const { return put(attr(line, "pull"), up ? "pull-up" : "pull-down"); }
  std::string value(int line) const { return get(attr(line, "value")); }

 private:
  std::string attr(int line, const char* name) const {
    return "/sys/devices/platform/" + device_ + "/" + chip_ + "/sim_gpio" + std::to_string(line) + "/" + name;
  }
  static bool put(const std::string& path, const std::string& text) {
    std::ofstream f(path);
    f << text;
    f.flush();
    return static_cast<bool>(f);
  }
  static std::string get(const std::string& path) {
    std::ifstream f(path);
    std::string s;
    std::getline(f, s);
    return s;
  }
  std::string dir_, chip_, device_;
  bool made_dir_ = false, made_bank_ = false, live_ = false;
};

class FixedClock final : public hal::Clock {
 public:
  std::int64_t now_ns() noexcept override { return now; }
  void sleep_until(std::int64_t) noexcept override {}
  std::int64_t now = 0;
};

TEST(GpioLines, GpioSimLinesAreReadAndDriven) {
  if (!GpioLines::available()) GTEST_SKIP() << "this build has no libgpiod (STEWART_WITH_GPIO=OFF)";
  SimChip chip;
  if (const std::string why = chip.make(); !why.empty()) GTEST_SKIP() << why;
  FixedClock clock;
  GpioLines g(&clock);
  g.set_initial_levels({true, false});
  const std::vector<DigitalSource> in{gpio(chip.chip(), 1), gpio("/dev/" + chip.chip(), 2)};
  const std::vector<DigitalSource> out{gpio(chip.chip(), 5), gpio(chip.chip(), 6)};
  ASSERT_TRUE(chip.pull(1, true));
  ASSERT_TRUE(chip.pull(2, false));
  const hal::Result r = g.configure(in, out);
  ASSERT_TRUE(r.ok) << r.message;
  // The initial levels are on the wire before the first write.
  EXPECT_EQ(chip.value(5), "1");
  EXPECT_EQ(chip.value(6), "0");
  clock.now = 123'000'000;
  std::array<hal::InputLevel, 2> lv{};
  g.read_inputs(lv);
  EXPECT_TRUE(lv[0].known);
  EXPECT_TRUE(lv[0].high);
  EXPECT_TRUE(lv[1].known);
  EXPECT_FALSE(lv[1].high);
  EXPECT_EQ(lv[0].stamp_ns, 123'000'000);
  ASSERT_TRUE(chip.pull(1, false));
  ASSERT_TRUE(chip.pull(2, true));
  clock.now = 124'000'000;
  g.read_inputs(lv);
  EXPECT_FALSE(lv[0].high);
  EXPECT_TRUE(lv[1].high);
  EXPECT_EQ(lv[1].stamp_ns, 124'000'000);
  const std::array<bool, 2> levels{false, true};
  g.write_outputs(levels);
  EXPECT_EQ(chip.value(5), "0");
  EXPECT_EQ(chip.value(6), "1");
  // A second request of a held line is the kernel's refusal, named.
  GpioLines other;
  const hal::Result busy = other.configure(std::vector<DigitalSource>{gpio(chip.chip(), 1)}, {});
  ASSERT_FALSE(busy.ok);
  EXPECT_NE(busy.message.find("cannot request line 1 of GPIO chip"), std::string::npos) << busy.message;
  EXPECT_NE(busy.message.find("in use by \"stewartd\""), std::string::npos) << busy.message;
  // An offset the chip does not have.
  const hal::Result range = other.configure(std::vector<DigitalSource>{gpio(chip.chip(), 8)}, {});
  ASSERT_FALSE(range.ok);
  EXPECT_NE(range.message.find("has lines 0..7"), std::string::npos) << range.message;
  // The cyclic path allocates nothing.
  const long long before = test::allocations();
  for (int c = 0; c < 10000; ++c) {
    g.read_inputs(lv);
    g.write_outputs(levels);
  }
  EXPECT_EQ(test::allocations() - before, 0);
}

}  // namespace
}  // namespace stewart::gpio
