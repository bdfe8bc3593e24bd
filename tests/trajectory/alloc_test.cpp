// Sampling a trajectory runs every control cycle: it must not allocate. This
// binary replaces the global operator new to count allocations around many
// samples of every trajectory type (and the desired-leg-motion helper).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <vector>

#include "stewart/model/platform.hpp"
#include "stewart/trajectory/paper.hpp"
#include "stewart/trajectory/sinusoid.hpp"
#include "stewart/trajectory/spline.hpp"

#include "support/alloc_counter.hpp"

namespace st = stewart::trajectory;

TEST(TrajectoryAllocations, SamplingAllocatesNothing) {
  const auto plat = stewart::reference_platform();
  const st::PaperTrajectory exact;
  const st::PaperTrajectory c1({st::CornerBlend::kC1, 0.2, 10.0});
  const st::PaperTrajectory c2({st::CornerBlend::kC2, 0.2, 10.0});
  const st::DemoSinusoid sine({0.8, 3.0, 10.0});
  std::vector<double> t;
  std::vector<stewart::Vec6> y;
  for (int k = 0; k <= 1000; ++k) {
    t.push_back(0.01 * k);
    y.push_back(c2.sample(0.01 * k).pose.as_vec());
  }
  const auto spline = st::SplineTrajectory::build(t, y);
  ASSERT_TRUE(spline);
  const std::vector<const st::Trajectory*> all{&exact, &c1, &c2, &sine, &*spline};

  // Prove the counter works before trusting a zero.
  const long before_probe = stewart::test::allocations();
  {
    // volatile: the compiler may otherwise elide a new/delete pair.
    int* volatile p = new int(1);
    delete p;
  }
  ASSERT_GT(stewart::test::allocations(), before_probe);

  double sink = 0.0;
  const long before = stewart::test::allocations();
  for (const st::Trajectory* traj : all) {
    for (int k = 0; k < 20000; ++k) {
      const double tk = -1.0 + 6e-4 * k;  // covers before start, corners and after end
      const st::PoseSample s = traj->sample(tk);
      const stewart::LegMotion m = st::desired_leg_motion(plat.geometry, s);
      sink += s.acc[0] + m.qdd[0];
    }
  }
  const long after = stewart::test::allocations();
  EXPECT_EQ(after - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
}
