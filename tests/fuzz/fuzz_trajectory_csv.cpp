// libFuzzer target: the trajectory CSV parser (firmware/trajectory csv.hpp,
// parse_csv_trajectory: header, comments, CRLF, numbers, time order, the
// reach checks of every row and between rows) on the reference platform,
// with one of the three spline end conditions (chosen by the input's length
// modulo 3: not-a-knot, natural, clamped at rest).
// Beyond "no crash, no sanitizer report": ok() exactly when there are no
// errors, every error formats as one non-empty line, at most kMaxCsvErrors
// are kept, and an accepted file samples to finite poses anywhere in time.
//
// Input format: the bytes are the CSV text, `t,X,Y,Z,alpha,beta,gamma`
// (s, m, rad). Seeds (tests/fuzz/corpus/trajectory_csv/): the shipped
// example firmware/trajectory/examples/heave_pitch.csv, a few rows of the
// paper's trajectory, and the error fixtures of tests/trajectory/fixtures/.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "stewart/model/platform.hpp"
#include "stewart/trajectory/csv.hpp"

using namespace stewart;

namespace {

void require(bool ok) {
  if (!ok) std::abort();
}

const PlatformDescription& platform() {
  static const PlatformDescription p = reference_platform();
  return p;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  constexpr trajectory::SplineEnd kEnds[] = {trajectory::SplineEnd::kNotAKnot, trajectory::SplineEnd::kNatural,
                                             trajectory::SplineEnd::kClampedRest};
  {
    const trajectory::SplineEnd end = kEnds[size % 3];
    trajectory::CsvLoadOptions opt;
    opt.end = end;
    const trajectory::CsvLoadResult r =
        trajectory::parse_csv_trajectory(text, "fuzz.csv", platform().geometry, platform().limits, opt);
    require(r.ok() == r.errors.empty());
    require(r.errors.size() <= trajectory::kMaxCsvErrors);
    require(r.errors_dropped == 0 || r.errors.size() == trajectory::kMaxCsvErrors);
    for (const trajectory::CsvError& e : r.errors) {
      const std::string line = e.to_string();
      require(!line.empty() && line.find('\n') == std::string::npos);
    }
    if (!r.ok()) {
      (void)r.error_text();
      return 0;
    }
    const trajectory::SplineTrajectory& traj = *r.trajectory;
    require(traj.size() >= 2 && traj.end_condition() == end);
    const double t0 = traj.start_time(), t1 = traj.duration();
    require(std::isfinite(t0) && std::isfinite(t1) && t0 < t1);
    for (int k = -1; k <= 17; ++k) {
      // Before, inside (without overflowing t1 - t0) and after the samples.
      const double a = static_cast<double>(k) / 16.0;
      const double t = k < 0 ? t0 - 1.0 : k > 16 ? t1 + 1.0 : t0 * (1.0 - a) + t1 * a;
      const trajectory::PoseSample s = traj.sample(t);
      require(s.pose.position.allFinite() && s.pose.angles.allFinite());
    }
  }
  return 0;
}
