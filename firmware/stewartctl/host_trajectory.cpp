#include "host_trajectory.hpp"

#include <cstdio>

#include "stewart/trajectory/csv.hpp"
#include "stewart/trajectory/paper.hpp"
#include "stewart/trajectory/sinusoid.hpp"

namespace stewartctl {

std::unique_ptr<stewart::trajectory::Trajectory> load_host_trajectory(const stewart::daemon::DaemonConfig& cfg,
                                                                       const std::string& name) {
  namespace trajectory = stewart::trajectory;
  if (name == "paper") return std::make_unique<trajectory::PaperTrajectory>();
  if (name == "demo") {
    trajectory::SinusoidOptions so;
    so.amplitude_scale = 0.8;
    return std::make_unique<trajectory::DemoSinusoid>(so);
  }
  trajectory::CsvLoadOptions opt;  // stewartd would reject what is outside its pose box
  opt.box = trajectory::PoseBox{cfg.limits.pose_min, cfg.limits.pose_max, "the [limits] pose box"};
  trajectory::CsvLoadResult csv = trajectory::load_csv_trajectory(name, cfg.platform, opt);
  if (!csv.ok()) {
    std::fprintf(stderr, "%s\n", csv.error_text().c_str());
    return nullptr;
  }
  return std::make_unique<trajectory::SplineTrajectory>(std::move(*csv.trajectory));
}

}  // namespace stewartctl
