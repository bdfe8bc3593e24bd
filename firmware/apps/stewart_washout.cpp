// stewart-washout: the on-board classical washout (stewart/cueing/washout.hpp)
// on three synthetic manoeuvres a vehicle host would send in MDA mode, at the
// loop rate, on the reference platform's envelope: a braking step, a
// coordinated turn and a runway roll with bumps. For each it writes
// DIR/washout-NAME.csv (the input, the pose about neutral, the specific force
// the occupant feels in the platform's axes against the scaled command) and,
// with gnuplot, DIR/washout-NAME.png (pose against time; felt against
// commanded), and prints one line of figures per manoeuvre.
//
//   stewart-washout --out DIR [--config FILE] [--rate HZ]
//
// --config: a TOML file whose [washout] table is used (every key optional;
// stewartd reads the same table once MDA mode drives it); its errors are
// printed file:line and the exit is 2.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "stewart/common/programs.hpp"
#include "stewart/config/reader.hpp"
#include "stewart/cueing/washout.hpp"
#include "stewart/cueing/manoeuvres.hpp"
#include "stewart/cueing/washout_config.hpp"
#include "stewart/model/platform.hpp"

namespace {

using stewart::Mat3;
using stewart::Vec3;
using namespace stewart::cueing;

constexpr double kG = 9.81;
constexpr double kPi = std::numbers::pi;

bool have_gnuplot() { return stewart::on_path("gnuplot"); }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Run the on-board classical washout on a braking step, a coordinated turn and a runway roll; write CSV and figures."};
  std::string out_dir, config_path;
  double rate = 1000.0;
  app.add_option("--out", out_dir, "Output folder (created)")->required();
  app.add_option("--config", config_path, "TOML file whose [washout] table to use (default: the defaults)");
  app.add_option("--rate", rate, "Loop rate [Hz]")->capture_default_str()->check(CLI::Range(50.0, 10000.0));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  WashoutConfig cfg;
  if (!config_path.empty()) {
    stewart::config::ConfigErrors errors;
    const auto doc = stewart::config::Document::load(config_path, errors);
    read_washout_config(doc.root().optional_table("washout"), cfg);
    if (!errors.empty()) {
      errors.sort_by_line();
      std::cerr << errors.text() << config_path << ": " << errors.size() << " error(s) in [washout]\n";
      return 2;
    }
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) {
    std::cerr << "stewart-washout: --out " << out_dir << ": " << ec.message() << "\n";
    return 1;
  }
  const stewart::PlatformDescription p = stewart::reference_platform();
  Envelope env;
  env.neutral = p.neutral;
  env.leg_min = p.limits.soft_min;
  env.leg_max = p.limits.soft_max;
  const double dt = 1.0 / rate;
  const bool plots = have_gnuplot();
  for (const Manoeuvre& m : stewart::cueing::manoeuvres()) {
    Washout w(cfg, dt);
    const std::string csv = out_dir + "/washout-" + m.name + ".csv";
    std::ofstream f(csv);
    f << "t,fx_cmd,fy_cmd,fz_cmd,p_cmd,q_cmd,r_cmd,X,Y,Z,alpha,beta,gamma,fx_felt,fy_felt,fz_felt,fx_want,fy_want,fz_want,scale\n";
    double max_dx = 0.0, max_tilt = 0.0, min_scale = 1.0;
    const int n = static_cast<int>(m.duration * rate);
    for (int k = 0; k < n; ++k) {
      const double t = (k + 1) * dt;
      const CueInput in = m.input(t - 0.5 * dt);
      CuePose pose = w.step(in);
      const double scale = scale_into_envelope(p.geometry, env, pose);
      min_scale = std::min(min_scale, scale);
      const Mat3 r = stewart::rotation_from_angles(pose.offset.tail<3>());
      const Vec3 felt = r.transpose() * (pose.acc.head<3>() + Vec3(0.0, 0.0, kG));
      const Vec3 want = cfg.force_scale * (in.specific_force - Vec3(0.0, 0.0, kG)) + Vec3(0.0, 0.0, kG);
      max_dx = std::max(max_dx, pose.offset.head<3>().cwiseAbs().maxCoeff());
      max_tilt = std::max(max_tilt, pose.offset.tail<3>().cwiseAbs().maxCoeff());
      if (k % 10 == 9) {
        char line[512];
        std::snprintf(line, sizeof line,
                      "%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n", t,
                      in.specific_force[0], in.specific_force[1], in.specific_force[2], in.angular_rate[0], in.angular_rate[1],
                      in.angular_rate[2], pose.offset[0], pose.offset[1], pose.offset[2], pose.offset[3], pose.offset[4],
                      pose.offset[5], felt[0], felt[1], felt[2], want[0], want[1], want[2], scale);
        f << line;
      }
    }
    f.close();
    std::printf("%s (%s): largest travel %.1f mm, largest angle %.2f deg, envelope scale down to %.3f; %s\n", m.name, m.title,
                max_dx * 1e3, max_tilt * 180.0 / kPi, min_scale, csv.c_str());
    if (!plots) continue;
    const std::string png = out_dir + "/washout-" + m.name + ".png";
    const std::string gp = out_dir + "/washout-" + m.name + ".gp";
    std::ofstream g(gp);
    g << "set terminal pngcairo size 1000,800 noenhanced\nset output '" << png << "'\nset datafile separator ','\n"
      << "set multiplot layout 2,1 title '" << m.title << "'\nset grid\nset xlabel 't [s]'\n"
      << "set ylabel 'travel [mm], angle [deg]'\n"
      << "plot '" << csv << "' u 1:($8*1000) w l t 'X', '' u 1:($9*1000) w l t 'Y', '' u 1:($10*1000) w l t 'Z', "
      << "'' u 1:($11*57.2958) w l t 'alpha', '' u 1:($12*57.2958) w l t 'beta', '' u 1:($13*57.2958) w l t 'gamma'\n"
      << "set ylabel 'specific force [m/s^2]'\n"
      << "plot '" << csv << "' u 1:14 w l t 'x felt', '' u 1:17 w l dt 2 t 'x commanded (scaled)', "
      << "'' u 1:15 w l t 'y felt', '' u 1:18 w l dt 2 t 'y commanded (scaled)', "
      << "'' u 1:($16-9.81) w l t 'z felt - g', '' u 1:($19-9.81) w l dt 2 t 'z commanded - g'\nunset multiplot\n";
    g.close();
    const std::string cmd = "gnuplot '" + gp + "' 2>&1";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "stewart-washout: gnuplot failed on %s\n", gp.c_str());
  }
  if (!plots) std::printf("figures skipped: gnuplot is not installed (apt-get install gnuplot-nox)\n");
  return 0;
}
