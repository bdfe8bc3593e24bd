// RoutedDigitalIo (hal/routed_digital_io.hpp): the GPIO lines to one
// backend, the others to the other, each reading landing at the runtime's
// index and each output level reaching its own backend's line; a half's
// refusal renumbered in the runtime's order; nothing allocated per cycle.
// Both halves are real DigitalIo backends: two SimDigitalIo.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "stewart/hal/routed_digital_io.hpp"
#include "stewart/sim/plant.hpp"
#include "stewart/sim/sim_digital_io.hpp"
#include "support/alloc_counter.hpp"

namespace stewart::hal {
namespace {

DigitalSource drive(int leg, int bit) {
  DigitalSource s;
  s.kind = DigitalSource::Kind::kDrive;
  s.leg = leg;
  s.bit = static_cast<std::uint8_t>(bit);
  return s;
}
DigitalSource io(int bit) {
  DigitalSource s;
  s.kind = DigitalSource::Kind::kIoModule;
  s.node = 20;
  s.bit = static_cast<std::uint8_t>(bit);
  return s;
}
DigitalSource gpio(int line) {
  DigitalSource s;
  s.kind = DigitalSource::Kind::kGpio;
  s.chip = "gpiochip0";
  s.line = line;
  return s;
}

struct Rig {
  sim::Plant plant{reference_platform(), sim::PlantConfig{}};
  sim::SimDigitalIo gpio_half{plant}, other_half{plant};
  RoutedDigitalIo routed{gpio_half, other_half};
  // Inputs: drive, GPIO, module, GPIO, drive; outputs: module, GPIO, module.
  std::vector<DigitalSource> in{drive(0, 31), gpio(4), io(0), gpio(7), drive(2, 1)};
  std::vector<DigitalSource> out{io(0), gpio(9), io(1)};
};

TEST(RoutedDigitalIo, SplitsTheLinesByKindInTheRuntimesOrder) {
  Rig r;
  r.routed.plan(r.in, r.out);
  ASSERT_EQ(r.routed.gpio_inputs().size(), 2u);
  EXPECT_EQ(r.routed.gpio_inputs()[0].line, 4);
  EXPECT_EQ(r.routed.gpio_inputs()[1].line, 7);
  ASSERT_EQ(r.routed.other_inputs().size(), 3u);
  EXPECT_EQ(r.routed.other_inputs()[0].kind, DigitalSource::Kind::kDrive);
  EXPECT_EQ(r.routed.other_inputs()[1].kind, DigitalSource::Kind::kIoModule);
  EXPECT_EQ(r.routed.other_inputs()[2].leg, 2);
  EXPECT_EQ(std::vector<std::size_t>(r.routed.gpio_input_indices().begin(), r.routed.gpio_input_indices().end()),
            (std::vector<std::size_t>{1, 3}));
  EXPECT_EQ(std::vector<std::size_t>(r.routed.other_input_indices().begin(), r.routed.other_input_indices().end()),
            (std::vector<std::size_t>{0, 2, 4}));
  ASSERT_EQ(r.routed.gpio_outputs().size(), 1u);
  EXPECT_EQ(r.routed.gpio_outputs()[0].line, 9);
  EXPECT_EQ(std::vector<std::size_t>(r.routed.other_output_indices().begin(), r.routed.other_output_indices().end()),
            (std::vector<std::size_t>{0, 2}));
  // plan() alone configures neither half.
  EXPECT_EQ(r.gpio_half.inputs(), 0);
  EXPECT_EQ(r.other_half.inputs(), 0);
}

TEST(RoutedDigitalIo, EachReadingLandsAtTheRuntimesIndex) {
  Rig r;
  ASSERT_TRUE(r.routed.configure(r.in, r.out).ok);
  EXPECT_EQ(r.gpio_half.inputs(), 2);
  EXPECT_EQ(r.other_half.inputs(), 3);
  // Distinct patterns on the two halves: a swapped index shows.
  r.gpio_half.set_input(0, true);
  r.gpio_half.set_input(1, false);
  r.other_half.set_input(0, false);
  r.other_half.set_input(1, true);
  r.other_half.set_input(2, true);
  std::array<InputLevel, 5> lv{};
  r.routed.read_inputs(lv);
  const std::array<bool, 5> want{false, true, true, false, true};
  for (std::size_t i = 0; i < lv.size(); ++i) {
    EXPECT_TRUE(lv[i].known) << "input " << i + 1;
    EXPECT_EQ(lv[i].high, want[i]) << "input " << i + 1;
  }
  r.gpio_half.set_input(1, true);
  r.other_half.set_input(2, false);
  r.routed.read_inputs(lv);
  EXPECT_TRUE(lv[3].high);
  EXPECT_FALSE(lv[4].high);
  // A half's silent line keeps its last reading there (the sim's rule), and only there.
  r.gpio_half.silence(1, true);
  r.gpio_half.set_input(1, false);
  lv[3] = InputLevel{};
  r.routed.read_inputs(lv);
  EXPECT_TRUE(lv[3].known);
  EXPECT_TRUE(lv[3].high);
  EXPECT_TRUE(lv[1].high);
}

TEST(RoutedDigitalIo, EachOutputLevelReachesItsOwnBackendsLine) {
  Rig r;
  ASSERT_TRUE(r.routed.configure(r.in, r.out).ok);
  const std::array<bool, 3> a{true, false, true};
  r.routed.write_outputs(a);
  EXPECT_TRUE(r.other_half.output(0));
  EXPECT_TRUE(r.other_half.output(1));
  EXPECT_FALSE(r.gpio_half.output(0));
  const std::array<bool, 3> b{false, true, false};
  r.routed.write_outputs(b);
  EXPECT_FALSE(r.other_half.output(0));
  EXPECT_FALSE(r.other_half.output(1));
  EXPECT_TRUE(r.gpio_half.output(0));
}

TEST(RoutedDigitalIo, AHalfsLineNumbersBecomeTheRuntimes) {
  Rig r;
  r.routed.plan(r.in, r.out);
  // The master numbers the lines it was given: its input 3 is the runtime's input 5.
  EXPECT_EQ(r.routed.in_runtime_order(false, "stewartd: can: input 3 (leg 3's digital inputs 0x60FD bit 1): why"),
            "stewartd: can: input 5 (leg 3's digital inputs 0x60FD bit 1): why");
  EXPECT_EQ(r.routed.in_runtime_order(true, "input 2 (GPIO gpiochip0 line 7): why"), "input 4 (GPIO gpiochip0 line 7): why");
  EXPECT_EQ(r.routed.in_runtime_order(false, "output 2 (CiA 401 ...): why"), "output 3 (CiA 401 ...): why");
  EXPECT_EQ(r.routed.in_runtime_order(true, "output 1 (GPIO gpiochip0 line 9): why"), "output 2 (GPIO gpiochip0 line 9): why");
  // No number, or none of the half's: unchanged.
  EXPECT_EQ(r.routed.in_runtime_order(true, "at most 32 input and output lines"), "at most 32 input and output lines");
  EXPECT_EQ(r.routed.in_runtime_order(true, "input 3 (x)"), "input 3 (x)");
}

TEST(RoutedDigitalIo, AHalfsRefusalIsTheConfigures) {
  Rig r;
  // 33 GPIO inputs: more than the sim simulates; its refusal comes back whole.
  std::vector<DigitalSource> many(33, gpio(1));
  const Result res = r.routed.configure(many, {});
  ASSERT_FALSE(res.ok);
  EXPECT_EQ(res.message, "the sim backend simulates at most 32 input and output lines");
}

TEST(RoutedDigitalIo, WithoutTheOtherBackendItsLinesAreRefused) {
  sim::Plant plant{reference_platform(), sim::PlantConfig{}};
  sim::SimDigitalIo g(plant);
  RoutedDigitalIo routed(g);
  const std::vector<DigitalSource> only_gpio{gpio(1)};
  EXPECT_TRUE(routed.configure(only_gpio, {}).ok);
  const std::vector<DigitalSource> in{gpio(1), drive(1, 3)};
  const Result res = routed.configure(in, {});
  ASSERT_FALSE(res.ok);
  EXPECT_EQ(res.message, "input 2 (leg 2's digital inputs 0x60FD bit 3): no backend serves this kind of line here");
  // The cyclic calls skip the missing half.
  std::array<InputLevel, 2> lv{};
  routed.read_inputs(lv);
  EXPECT_TRUE(lv[0].known);
  EXPECT_FALSE(lv[1].known);
  sim::SimDigitalIo o(plant);
  routed.set_other(o);
  EXPECT_TRUE(routed.configure(in, {}).ok);
}

TEST(RoutedDigitalIo, NoAllocationOver100kCycles) {
  Rig r;
  ASSERT_TRUE(r.routed.configure(r.in, r.out).ok);
  std::array<InputLevel, 5> lv{};
  std::array<bool, 3> levels{};
  const long long before = test::allocations();
  for (int c = 0; c < 100000; ++c) {
    r.routed.read_inputs(lv);
    levels[static_cast<std::size_t>(c % 3)] = (c & 1) != 0;
    r.routed.write_outputs(levels);
  }
  EXPECT_EQ(test::allocations() - before, 0);
}

}  // namespace
}  // namespace stewart::hal
