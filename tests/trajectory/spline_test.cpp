// The cubic spline behind CSV trajectories: polynomial reproduction for each
// end condition, C2 continuity at the knots, holds outside the samples, and
// rejection of bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "stewart/trajectory/sinusoid.hpp"
#include "stewart/trajectory/spline.hpp"

namespace st = stewart::trajectory;
using stewart::Vec6;

namespace {

// Irregular knots, so uniform-spacing shortcuts cannot hide a bug.
std::vector<double> knots() { return {0.0, 0.3, 0.45, 1.0, 1.2, 1.9, 2.0, 2.6}; }

struct Cubic {
  Vec6 c0, c1, c2, c3;
  Vec6 f(double t) const { return c0 + t * (c1 + t * (c2 + t * c3)); }
  Vec6 d(double t) const { return c1 + t * (2 * c2 + 3 * t * c3); }
  Vec6 dd(double t) const { return 2 * c2 + 6 * t * c3; }
};

Cubic some_cubic() {
  Cubic c;
  c.c0 << 0.1, -0.2, 2.0, 0.01, 0.0, -0.03;
  c.c1 << 0.5, 0.1, -0.3, 0.2, 0.05, 0.0;
  c.c2 << -0.4, 0.3, 0.2, -0.1, 0.07, 0.02;
  c.c3 << 0.2, -0.1, 0.05, 0.03, -0.02, 0.01;
  return c;
}

template <class F>
std::vector<Vec6> sample_at(const std::vector<double>& t, F f) {
  std::vector<Vec6> y;
  for (double ti : t) y.push_back(f(ti));
  return y;
}

}  // namespace

TEST(Spline, NotAKnotReproducesCubic) {
  const auto t = knots();
  const Cubic c = some_cubic();
  const auto s = st::SplineTrajectory::build(t, sample_at(t, [&](double x) { return c.f(x); }));
  ASSERT_TRUE(s);
  for (int k = 0; k <= 260; ++k) {
    const double x = 0.01 * k;
    const auto p = s->sample(x);
    ASSERT_LT((p.pose.as_vec() - c.f(x)).cwiseAbs().maxCoeff(), 1e-12) << x;
    if (x > 0.0 && x < 2.6) {
      ASSERT_LT((p.rate - c.d(x)).cwiseAbs().maxCoeff(), 1e-11) << x;
      ASSERT_LT((p.acc - c.dd(x)).cwiseAbs().maxCoeff(), 1e-10) << x;
    }
  }
}

TEST(Spline, NotAKnotWithFourAndThreeSamples) {
  const Cubic c = some_cubic();
  const std::vector<double> t4{0.0, 0.4, 1.1, 1.5};
  const auto s4 = st::SplineTrajectory::build(t4, sample_at(t4, [&](double x) { return c.f(x); }));
  ASSERT_TRUE(s4);
  EXPECT_LT((s4->sample(0.77).pose.as_vec() - c.f(0.77)).cwiseAbs().maxCoeff(), 1e-12);
  // Three samples: the parabola through them, so a parabola is reproduced.
  Cubic q = c;
  q.c3.setZero();
  const std::vector<double> t3{0.0, 0.4, 1.1};
  const auto s3 = st::SplineTrajectory::build(t3, sample_at(t3, [&](double x) { return q.f(x); }));
  ASSERT_TRUE(s3);
  EXPECT_LT((s3->sample(0.9).pose.as_vec() - q.f(0.9)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((s3->sample(0.9).acc - q.dd(0.9)).cwiseAbs().maxCoeff(), 1e-11);
}

TEST(Spline, NaturalReproducesLineButNotCubic) {
  const auto t = knots();
  Cubic line = some_cubic();
  line.c2.setZero();
  line.c3.setZero();
  const auto s = st::SplineTrajectory::build(t, sample_at(t, [&](double x) { return line.f(x); }),
                                             st::SplineEnd::kNatural);
  ASSERT_TRUE(s);
  for (double x : {0.1, 0.7, 1.55, 2.5}) {
    EXPECT_LT((s->sample(x).pose.as_vec() - line.f(x)).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT((s->sample(x).rate - line.d(x)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT(s->sample(x).acc.cwiseAbs().maxCoeff(), 1e-12);
  }
  const Cubic c = some_cubic();
  const auto sc = st::SplineTrajectory::build(t, sample_at(t, [&](double x) { return c.f(x); }),
                                              st::SplineEnd::kNatural);
  ASSERT_TRUE(sc);
  // Natural ends force zero curvature where the cubic has some.
  EXPECT_LT(sc->sample(1e-9).acc.cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_GT(c.dd(0.0).cwiseAbs().maxCoeff(), 0.1);
}

TEST(Spline, ClampedRestReproducesCubicWithZeroEndSlopes) {
  const auto t = knots();
  const double T = t.back();
  // y = a (3 (x/T)^2 - 2 (x/T)^3): zero slope at 0 and T.
  Vec6 a;
  a << 0.2, -0.1, 0.3, 0.05, -0.02, 0.01;
  auto f = [&](double x) { const double u = x / T; return Vec6(a * (3 * u * u - 2 * u * u * u)); };
  const auto s = st::SplineTrajectory::build(t, sample_at(t, f), st::SplineEnd::kClampedRest);
  ASSERT_TRUE(s);
  for (int k = 0; k <= 26; ++k) {
    const double x = 0.1 * k;
    EXPECT_LT((s->sample(x).pose.as_vec() - f(x)).cwiseAbs().maxCoeff(), 1e-12) << x;
  }
  // Rate continuous into the holds.
  EXPECT_LT(s->sample(1e-9).rate.cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT(s->sample(T - 1e-9).rate.cwiseAbs().maxCoeff(), 1e-8);
}

TEST(Spline, C2AtKnotsAndInterpolatesSamples) {
  const st::DemoSinusoid sin({0.5, 3.0, 10.0});
  std::vector<double> t;
  for (int k = 0; k <= 40; ++k) t.push_back(0.05 * k + 0.01 * std::sin(k));
  const auto y = sample_at(t, [&](double x) { return sin.sample(x).pose.as_vec(); });
  for (auto end : {st::SplineEnd::kNotAKnot, st::SplineEnd::kNatural, st::SplineEnd::kClampedRest}) {
    const auto s = st::SplineTrajectory::build(t, y, end);
    ASSERT_TRUE(s);
    EXPECT_EQ(s->end_condition(), end);
    const double e = 1e-9;
    for (std::size_t i = 0; i < t.size(); ++i) {
      EXPECT_LT((s->sample(t[i]).pose.as_vec() - y[i]).cwiseAbs().maxCoeff(), 1e-13);
      if (i == 0 || i + 1 == t.size()) continue;
      const auto l = s->sample(t[i] - e);
      const auto r = s->sample(t[i] + e);
      EXPECT_LT((l.rate - r.rate).cwiseAbs().maxCoeff(), 1e-6) << to_string(end) << " knot " << i;
      EXPECT_LT((l.acc - r.acc).cwiseAbs().maxCoeff(), 1e-5) << to_string(end) << " knot " << i;
    }
  }
}

TEST(Spline, ConvergesToSmoothTrajectory) {
  const st::DemoSinusoid sin({0.5, 3.0, 10.0});
  std::vector<double> t;
  for (int k = 0; k <= 200; ++k) t.push_back(0.01 * k);
  const auto s = st::SplineTrajectory::build(t, sample_at(t, [&](double x) { return sin.sample(x).pose.as_vec(); }));
  ASSERT_TRUE(s);
  for (double x = 0.2; x < 1.8; x += 0.0137) {
    const auto want = sin.sample(x);
    const auto got = s->sample(x);
    // Cubic spline errors: O(h^4) position, O(h^3) rate, O(h^2) acceleration.
    ASSERT_LT((got.pose.as_vec() - want.pose.as_vec()).cwiseAbs().maxCoeff(), 1e-8);
    ASSERT_LT((got.rate - want.rate).cwiseAbs().maxCoeff(), 1e-5);
    ASSERT_LT((got.acc - want.acc).cwiseAbs().maxCoeff(), 5e-3);
  }
}

TEST(Spline, HoldsEndPosesWithZeroRate) {
  const std::vector<double> t{1.0, 2.0, 3.0};
  std::vector<Vec6> y(3, Vec6::Zero());
  y[0][2] = 2.0;
  y[1][2] = 2.2;
  y[2][2] = 2.1;
  const auto s = st::SplineTrajectory::build(t, y);
  ASSERT_TRUE(s);
  EXPECT_DOUBLE_EQ(s->start_time(), 1.0);
  EXPECT_DOUBLE_EQ(s->duration(), 3.0);
  for (double x : {-5.0, 0.0, 1.0}) {
    EXPECT_DOUBLE_EQ(s->sample(x).pose.position.z(), 2.0);
    EXPECT_EQ(s->sample(x).rate.norm(), 0.0);
  }
  for (double x : {3.0, 3.5, 100.0}) {
    EXPECT_DOUBLE_EQ(s->sample(x).pose.position.z(), 2.1);
    EXPECT_EQ(s->sample(x).acc.norm(), 0.0);
  }
  EXPECT_DOUBLE_EQ(s->sample(std::nan("")).pose.position.z(), 2.0);
}

TEST(Spline, RejectsBadInput) {
  const std::vector<Vec6> y2(2, Vec6::Zero());
  EXPECT_FALSE(st::SplineTrajectory::build(std::vector<double>{0.0}, std::vector<Vec6>(1, Vec6::Zero())));
  EXPECT_FALSE(st::SplineTrajectory::build(std::vector<double>{0.0, 0.0}, y2));
  EXPECT_FALSE(st::SplineTrajectory::build(std::vector<double>{1.0, 0.5}, y2));
  EXPECT_FALSE(st::SplineTrajectory::build(std::vector<double>{0.0, 1.0, 2.0}, y2));
  std::vector<Vec6> bad = y2;
  bad[1][3] = std::nan("");
  EXPECT_FALSE(st::SplineTrajectory::build(std::vector<double>{0.0, 1.0}, bad));
  EXPECT_TRUE(st::SplineTrajectory::build(std::vector<double>{0.0, 1.0}, y2));
}
