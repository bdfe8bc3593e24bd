// Trajectory files: CSV with the header row `t,X,Y,Z,alpha,beta,gamma`
// (seconds, metres, radians), one pose per row, lines starting with '#'
// (after optional blanks) are comments, blank lines are skipped, CRLF is
// accepted. Loading validates everything and collects every error, each as
// `file:line: column: message`; nothing throws. A loaded file becomes a
// SplineTrajectory (see spline.hpp for interpolation and end behaviour).
//
// Checks: header present and exact (names trimmed, case-sensitive); 7 fields
// per row; every field a number and finite; time strictly increasing; at least
// 2 rows; every row's pose reachable -- all leg lengths inside
// [soft_min, soft_max] -- and the interpolated path too (checked at
// kReachChecksPerSegment points inside every segment, which catches spline
// overshoot between rows), and inside CsvLoadOptions::box when one is given.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "stewart/model/platform.hpp"
#include "stewart/trajectory/spline.hpp"
#include "stewart/trajectory/trajectory.hpp"

namespace stewart::trajectory {

inline constexpr int kReachChecksPerSegment = 4;
inline constexpr std::size_t kMaxCsvErrors = 200;  // further errors are counted, not kept

struct CsvError {
  std::string file;
  int line = 0;        // 1-based physical line (comments and header count)
  std::string column;  // "t", "X", ..., "gamma"; "row" for the whole row; "file" for the file
  std::string message;
  std::string to_string() const;  // "file:line: column: message"
};

struct CsvLoadResult {
  std::optional<SplineTrajectory> trajectory;  // set iff errors is empty
  std::vector<CsvError> errors;
  std::size_t errors_dropped = 0;  // errors beyond kMaxCsvErrors
  bool ok() const noexcept { return trajectory.has_value(); }
  std::string error_text() const;  // all errors, one per line
};

// An optional box every pose (rows and the interpolated path) must lie in,
// per axis X, Y, Z [m], alpha, beta, gamma [rad]: stewartd passes its
// [limits] pose_min/pose_max, so a file outside the workspace is refused
// before anything moves. `source` names it in messages.
struct PoseBox {
  Vec6 min = Vec6::Zero();
  Vec6 max = Vec6::Zero();
  std::string source = "the pose box";
};

struct CsvLoadOptions {
  SplineEnd end = SplineEnd::kNotAKnot;
  std::optional<PoseBox> box;
};

// Parses text already in memory; `name` is used as the file name in errors.
CsvLoadResult parse_csv_trajectory(std::string_view text, std::string_view name, const Geometry& g,
                                   const LegLimits& limits, const CsvLoadOptions& opt = {});
CsvLoadResult load_csv_trajectory(const std::string& path, const Geometry& g,
                                  const LegLimits& limits, const CsvLoadOptions& opt = {});
CsvLoadResult load_csv_trajectory(const std::string& path, const PlatformDescription& platform,
                                  const CsvLoadOptions& opt = {});

struct CsvWriteOptions {
  double rate_hz = 100.0;  // samples per second
  double t_begin = 0.0;    // [s]
  // [s]; not set: the trajectory's duration(). The last row is always t_end.
  std::optional<double> t_end;
  std::string comment;     // written as '#' lines before the header (may hold '\n')
};

// Writes rows t_begin + k / rate_hz (k = 0, 1, ...) and t_end, every value in
// shortest round-trip form (reading it back gives the same double).
// Returns an error message, or nullopt on success.
std::optional<std::string> write_csv_trajectory(std::ostream& out, const Trajectory& traj,
                                                const CsvWriteOptions& opt = {});
std::optional<std::string> write_csv_trajectory(const std::string& path, const Trajectory& traj,
                                                const CsvWriteOptions& opt = {});

}  // namespace stewart::trajectory
