// CSV trajectory files: a validating loader that collects every error with
// its line, and a writer in shortest round-trip number form. Both run at the
// edges (configure time, tools), so they may allocate; nothing here is called
// from the control loop.
#include "stewart/trajectory/csv.hpp"

#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <ostream>
#include <sstream>

namespace stewart::trajectory {

namespace {

constexpr std::array<std::string_view, 7> kColumns{"t", "X", "Y", "Z", "alpha", "beta", "gamma"};
constexpr std::string_view kHeader = "t,X,Y,Z,alpha,beta,gamma";

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// Splits on ',' into at most out.size() fields; returns the true field count.
std::size_t split(std::string_view line, std::array<std::string_view, 8>& out) {
  std::size_t count = 0;
  while (true) {
    const auto comma = line.find(',');
    const std::string_view field = trim(line.substr(0, comma));
    if (count < out.size()) out[count] = field;
    ++count;
    if (comma == std::string_view::npos) break;
    line.remove_prefix(comma + 1);
  }
  return count;
}

std::string fmt(const char* format, double v) {
  std::array<char, 64> buf{};
  std::snprintf(buf.data(), buf.size(), format, v);
  return buf.data();
}

// Shortest text that reads back as the same double (what the file most likely said).
std::string shortest(double v) {
  std::array<char, 32> buf{};
  const auto [ptr, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  return ec == std::errc() ? std::string(buf.data(), ptr) : std::string("?");
}

enum class NumberStatus { kOk, kEmpty, kNotANumber, kOutOfRange };

NumberStatus parse_number(std::string_view s, double& v) {
  if (s.empty()) return NumberStatus::kEmpty;
  if (s.front() == '+') s.remove_prefix(1);  // from_chars rejects a leading '+'
  const char* end = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(s.data(), end, v);
  if (ec == std::errc::result_out_of_range) return NumberStatus::kOutOfRange;
  if (ec != std::errc() || ptr != end) return NumberStatus::kNotANumber;
  return NumberStatus::kOk;
}

class Collector {
 public:
  Collector(std::string_view file, CsvLoadResult& r) : file_(file), r_(r) {}
  void add(int line, std::string_view column, std::string message) {
    if (r_.errors.size() >= kMaxCsvErrors) {
      ++r_.errors_dropped;
      return;
    }
    r_.errors.push_back(CsvError{std::string(file_), line, std::string(column), std::move(message)});
  }
  bool any() const { return !r_.errors.empty(); }

 private:
  std::string_view file_;
  CsvLoadResult& r_;
};

// Reports every leg outside the soft limits; returns true if all are inside.
bool check_pose(const Geometry& g, const LegLimits& limits, const Vec6& x, int line,
                const std::string& where, Collector& err, const std::optional<PoseBox>& box) {
  bool ok = true;
  if (box) {
    static constexpr const char* kAxis[6] = {"X", "Y", "Z", "alpha", "beta", "gamma"};
    for (int i = 0; i < 6; ++i) {
      const bool angle = i >= 3;
      const char* unit = angle ? " rad" : " m";
      if (x[i] >= box->min[i] && x[i] <= box->max[i]) continue;
      ok = false;
      const bool low = x[i] < box->min[i];
      err.add(line, kAxis[i],
              where + kAxis[i] + " = " + fmt("%.6g", x[i]) + unit + " is " + (low ? "below " : "above ") + box->source + "'s " +
                  (low ? "min " : "max ") + fmt("%.6g", low ? box->min[i] : box->max[i]) + unit + " (allowed: " +
                  fmt("%.6g", box->min[i]) + " .. " + fmt("%.6g", box->max[i]) + unit + ")");
    }
  }
  const LegVec l = leg_lengths(g, Pose::from_vec(x));
  for (int i = 0; i < kLegs; ++i) {
    const double li = l[i];
    if (li >= limits.soft_min && li <= limits.soft_max) continue;
    ok = false;
    std::string msg = where + "leg " + std::to_string(i + 1) + " length " + fmt("%.4f", li) + " m is ";
    if (li < limits.soft_min) {
      msg += "below the soft limit " + fmt("%.4g", limits.soft_min) + " m";
    } else if (li > limits.soft_max) {
      msg += "above the soft limit " + fmt("%.4g", limits.soft_max) + " m";
    } else {
      msg += "not finite";
    }
    msg += " (allowed: " + fmt("%.4g", limits.soft_min) + " .. " + fmt("%.4g", limits.soft_max) + " m)";
    err.add(line, "pose", std::move(msg));
  }
  return ok;
}

}  // namespace

std::string CsvError::to_string() const {
  return file + ":" + std::to_string(line) + ": " + column + ": " + message;
}

std::string CsvLoadResult::error_text() const {
  std::string s;
  for (const auto& e : errors) s += e.to_string() + "\n";
  if (errors_dropped > 0) s += "(" + std::to_string(errors_dropped) + " more errors not shown)\n";
  return s;
}

CsvLoadResult parse_csv_trajectory(std::string_view text, std::string_view name, const Geometry& g,
                                   const LegLimits& limits, const CsvLoadOptions& opt) {
  CsvLoadResult result;
  Collector err(name, result);
  if (!(limits.soft_min < limits.soft_max)) {
    err.add(0, "file", "the soft leg limits [" + fmt("%g", limits.soft_min) + ", " +
                           fmt("%g", limits.soft_max) +
                           "] m are empty: pass the platform's LegLimits");
  }

  std::vector<double> times;
  std::vector<Vec6> poses;
  std::vector<int> lines;  // physical line of each accepted row
  bool header_seen = false;
  int line_no = 0;
  int data_rows = 0;
  double last_time = 0.0;
  int last_time_line = 0;
  bool have_last_time = false;

  std::size_t pos = 0;
  while (pos < text.size()) {
    const auto nl = text.find('\n', pos);
    const std::string_view raw =
        text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    ++line_no;
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') continue;

    std::array<std::string_view, 8> f{};
    const std::size_t nf = split(line, f);

    if (!header_seen) {
      header_seen = true;
      bool exact = nf == kColumns.size();
      for (std::size_t i = 0; exact && i < kColumns.size(); ++i) exact = f[i] == kColumns[i];
      if (exact) continue;
      double probe = 0.0;
      if (parse_number(f[0], probe) == NumberStatus::kOk) {
        err.add(line_no, "row",
                "missing header row: the first non-comment line must be `" + std::string(kHeader) + "`");
        // Fall through: parse this line as data so its own errors are reported too.
      } else {
        err.add(line_no, "row",
                "header is `" + std::string(line) + "`, expected `" + std::string(kHeader) + "`");
        continue;
      }
    }

    ++data_rows;
    if (nf != kColumns.size()) {
      err.add(line_no, "row",
              std::to_string(kColumns.size()) + " fields expected (" + std::string(kHeader) +
                  "), found " + std::to_string(nf));
      continue;
    }
    Vec6 x;
    double t = 0.0;
    bool row_ok = true;
    for (std::size_t c = 0; c < kColumns.size(); ++c) {
      double v = 0.0;
      const std::string col(kColumns[c]);
      switch (parse_number(f[c], v)) {
        case NumberStatus::kOk:
          break;
        case NumberStatus::kEmpty:
          err.add(line_no, col, "empty field, expected a number");
          row_ok = false;
          continue;
        case NumberStatus::kNotANumber:
          err.add(line_no, col, "`" + std::string(f[c]) + "` is not a number");
          row_ok = false;
          continue;
        case NumberStatus::kOutOfRange:
          err.add(line_no, col, "`" + std::string(f[c]) + "` is out of the range of a double");
          row_ok = false;
          continue;
      }
      if (!std::isfinite(v)) {
        err.add(line_no, col, "`" + std::string(f[c]) + "` is not finite, expected a finite number");
        row_ok = false;
        continue;
      }
      if (c == 0) {
        t = v;
      } else {
        x[static_cast<Eigen::Index>(c - 1)] = v;
      }
    }
    if (!row_ok) continue;
    if (have_last_time && !(t > last_time)) {
      err.add(line_no, "t",
              "time " + shortest(t) + " s is not after " + shortest(last_time) +
                  " s of line " + std::to_string(last_time_line) + " (times must increase strictly)");
      continue;
    }
    have_last_time = true;
    last_time = t;
    last_time_line = line_no;
    check_pose(g, limits, x, line_no, "", err, opt.box);
    times.push_back(t);
    poses.push_back(x);
    lines.push_back(line_no);
  }

  const int last_line = line_no == 0 ? 1 : line_no;
  if (!header_seen) {
    err.add(last_line, "file", "no header row and no data: expected `" + std::string(kHeader) +
                                   "` followed by at least 2 rows");
  } else if (data_rows < 2) {
    err.add(last_line, "file",
            std::to_string(data_rows) + " data row" + (data_rows == 1 ? "" : "s") +
                " at end of file, at least 2 are needed");
  }
  if (err.any()) return result;

  auto spline = SplineTrajectory::build(times, poses, opt.end);
  if (!spline) {
    err.add(last_line, "file", "internal error: spline construction rejected validated data");
    return result;
  }
  // Between rows the spline can overshoot the samples: check inside every segment.
  for (std::size_t i = 0; i + 1 < times.size(); ++i) {
    for (int j = 1; j <= kReachChecksPerSegment; ++j) {
      const double s = static_cast<double>(j) / (kReachChecksPerSegment + 1);
      const double t = times[i] + s * (times[i + 1] - times[i]);
      const std::string where = "interpolated path between lines " + std::to_string(lines[i]) +
                                " and " + std::to_string(lines[i + 1]) + " at t = " +
                                fmt("%.6g", t) + " s: ";
      if (!check_pose(g, limits, spline->sample(t).pose.as_vec(), lines[i], where, err, opt.box)) break;
    }
  }
  if (err.any()) return result;
  result.trajectory = std::move(spline);
  return result;
}

CsvLoadResult load_csv_trajectory(const std::string& path, const Geometry& g,
                                  const LegLimits& limits, const CsvLoadOptions& opt) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    CsvLoadResult r;
    r.errors.push_back(CsvError{path, 0, "file", std::string("cannot open: ") + std::strerror(errno)});
    return r;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_csv_trajectory(ss.str(), path, g, limits, opt);
}

CsvLoadResult load_csv_trajectory(const std::string& path, const PlatformDescription& platform,
                                  const CsvLoadOptions& opt) {
  return load_csv_trajectory(path, platform.geometry, platform.limits, opt);
}

namespace {

void put(std::ostream& out, double v) {
  std::array<char, 32> buf{};
  const auto [ptr, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), v);
  out.write(buf.data(), ec == std::errc() ? ptr - buf.data() : 0);
}

}  // namespace

std::optional<std::string> write_csv_trajectory(std::ostream& out, const Trajectory& traj,
                                                const CsvWriteOptions& opt) {
  const double t_end = opt.t_end.value_or(traj.duration());
  if (!(opt.rate_hz > 0.0) || !std::isfinite(opt.rate_hz)) {
    return "rate_hz = " + fmt("%g", opt.rate_hz) + ": expected a finite rate > 0";
  }
  if (!std::isfinite(opt.t_begin) || !std::isfinite(t_end) || !(t_end > opt.t_begin)) {
    return "time span [" + fmt("%g", opt.t_begin) + ", " + fmt("%g", t_end) +
           "] s: expected finite t_begin < t_end";
  }
  const double span_samples = (t_end - opt.t_begin) * opt.rate_hz;
  if (span_samples > 1e8) {
    return "time span times rate gives " + fmt("%.3g", span_samples) + " rows: at most 1e8";
  }
  // The tolerance keeps a final grid point that only rounding puts before
  // t_end from becoming a near-duplicate row.
  const auto n = static_cast<long>(std::ceil(span_samples - 1e-9));

  if (!opt.comment.empty()) {
    std::size_t p = 0;
    while (p <= opt.comment.size()) {
      const auto nl = opt.comment.find('\n', p);
      out << "# " << opt.comment.substr(p, nl == std::string::npos ? std::string::npos : nl - p)
          << '\n';
      if (nl == std::string::npos) break;
      p = nl + 1;
    }
  }
  out << kHeader << '\n';
  auto row = [&](double t) {
    const Vec6 x = traj.sample(t).pose.as_vec();
    put(out, t);
    for (Eigen::Index i = 0; i < 6; ++i) {
      out << ',';
      put(out, x[i]);
    }
    out << '\n';
  };
  for (long k = 0; k < n; ++k) row(opt.t_begin + static_cast<double>(k) / opt.rate_hz);
  row(t_end);
  out.flush();
  if (!out) return std::string("write failed");
  return std::nullopt;
}

std::optional<std::string> write_csv_trajectory(const std::string& path, const Trajectory& traj,
                                                const CsvWriteOptions& opt) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return path + ": cannot open for writing: " + std::strerror(errno);
  if (auto e = write_csv_trajectory(out, traj, opt)) return path + ": " + *e;
  out.close();
  if (!out) return path + ": write failed on close";
  return std::nullopt;
}

}  // namespace stewart::trajectory
