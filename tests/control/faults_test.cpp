// Every law, every input channel: a non-finite value gives a fault status, a
// zero force and an untouched state; dt is clamped; A-S without context faults.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "stewart/control/factory.hpp"
#include "stewart/model/platform.hpp"

namespace stewart::control {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Inputs {
  LegMeasurement m;
  LegReference ref;
  PlatformContext ctx;
};

Inputs nominal(const stewart::PlatformDescription& pd) {
  Inputs in;
  Pose pose;
  pose.position = Vec3(0.1, 0.1, 3.0);
  in.ref.q = stewart::leg_lengths(pd.geometry, pose);
  in.ref.qd.setConstant(0.01);
  in.m.q = in.ref.q.array() - 0.001;
  in.m.qd.setZero();
  in.ctx.position = pose.position;
  return in;
}

class AllLaws : public ::testing::TestWithParam<const char*> {};

TEST_P(AllLaws, NonFiniteInputGivesFaultAndZeroForce) {
  const auto pd = stewart::reference_platform();
  const stewart::Dynamics dyn(pd.geometry, pd.mass);
  MakeResult made = make_controller(GetParam(), &dyn);
  ASSERT_TRUE(made) << made.error;
  Controller& ctl = *made.controller;
  const Inputs good = nominal(pd);
  ASSERT_FALSE(is_fault(ctl.step(good.m, good.ref, good.ctx, 0.001).status));
  const ControllerView before = ctl.view();

  for (double bad : {kNan, kInf, -kInf}) {
    for (int channel = 0; channel < 5; ++channel) {
      for (int leg = 0; leg < 6; ++leg) {
        Inputs in = good;
        LegVec* v[] = {&in.m.q, &in.m.qd, &in.ref.q, &in.ref.qd, &in.ref.qdd};
        (*v[channel])[leg] = bad;
        const ControlOutput out = ctl.step(in.m, in.ref, in.ctx, 0.001);
        EXPECT_EQ(out.status, ControlStatus::kFaultNonFiniteInput);
        EXPECT_EQ(out.leg, leg);
        EXPECT_TRUE(out.force.isZero(0.0)) << "channel " << channel;
      }
    }
    Inputs in = good;
    in.ctx.twist[2] = bad;
    EXPECT_EQ(ctl.step(in.m, in.ref, in.ctx, 0.001).status, ControlStatus::kFaultNonFiniteInput);
    const ControlOutput out = ctl.step(good.m, good.ref, good.ctx, bad);
    EXPECT_EQ(out.status, ControlStatus::kFaultNonFiniteInput);
    EXPECT_TRUE(out.force.isZero(0.0));
  }
  // Faulted steps left the state alone.
  EXPECT_EQ(ctl.view().steps, before.steps);
  EXPECT_EQ(ctl.view().kr_hat, before.kr_hat);
  EXPECT_EQ(ctl.view().theta_hat, before.theta_hat);
  EXPECT_EQ(ctl.view().integral, before.integral);
  // And the law runs again with good inputs: faults are not latched here.
  EXPECT_FALSE(is_fault(ctl.step(good.m, good.ref, good.ctx, 0.001).status));
}

TEST_P(AllLaws, DtIsClamped) {
  const auto pd = stewart::reference_platform();
  const stewart::Dynamics dyn(pd.geometry, pd.mass);
  MakeResult made = make_controller(GetParam(), &dyn);
  ASSERT_TRUE(made) << made.error;
  const Inputs in = nominal(pd);
  EXPECT_EQ(made.controller->step(in.m, in.ref, in.ctx, 1.0).status, ControlStatus::kDtClamped);
  EXPECT_EQ(made.controller->view().dt, kMaxDt);
  EXPECT_EQ(made.controller->step(in.m, in.ref, in.ctx, -1.0).status, ControlStatus::kDtClamped);
  EXPECT_EQ(made.controller->view().dt, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Control, AllLaws, ::testing::Values("proposed", "proposed-paper", "sun", "pid", "as"));

TEST(Faults, AsWithoutContextFaults) {
  const auto pd = stewart::reference_platform();
  const stewart::Dynamics dyn(pd.geometry, pd.mass);
  MakeResult made = make_controller("as", &dyn);
  ASSERT_TRUE(made);
  const Inputs in = nominal(pd);
  const ControlOutput out = made.controller->step(in.m, in.ref, 0.001);
  EXPECT_EQ(out.status, ControlStatus::kFaultMissingContext);
  EXPECT_TRUE(out.force.isZero(0.0));
}

TEST(Faults, LengthNormalisedRejectsNonPositiveDesiredLength) {
  ProposedController ctl(proposed_paper_gains());
  LegMeasurement m;
  LegReference ref;
  ref.q.setConstant(3.5);
  ref.q[3] = 0.0;
  const ControlOutput out = ctl.step(m, ref, 0.001);
  EXPECT_EQ(out.status, ControlStatus::kFaultInvalidReference);
  EXPECT_TRUE(out.force.isZero(0.0));
}

TEST(Factory, UnknownNameAndMissingDynamicsAreExplained) {
  const MakeResult unknown = make_controller("lqr");
  EXPECT_FALSE(unknown);
  EXPECT_EQ(unknown.error, "unknown controller 'lqr'; accepted: proposed, proposed-paper, sun, pid, as");
  const MakeResult as = make_controller("as");
  EXPECT_FALSE(as);
  EXPECT_NE(as.error.find("needs the platform dynamics"), std::string::npos);
  ControllerGains g = default_gains("pid");
  g.pid.ki = 0.0;
  const MakeResult pid = make_controller("pid", g);
  EXPECT_FALSE(pid);
  EXPECT_NE(pid.error.find("Ki = 0: a finite number > 0"), std::string::npos) << pid.error;
  for (const std::string& n : controller_names()) {
    const auto pd = stewart::reference_platform();
    const stewart::Dynamics dyn(pd.geometry, pd.mass);
    const MakeResult r = make_controller(n, &dyn);
    ASSERT_TRUE(r) << n << ": " << r.error;
    EXPECT_EQ(std::string(r.controller->name()), n);
  }
}

}  // namespace
}  // namespace stewart::control
