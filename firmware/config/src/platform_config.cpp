// [platform] loader: the schema (which keys, which ranges) is written once, in
// the field tables below, and used both to read a file and to check a
// description built in code (check_platform). The checks that involve several
// values (joints, limit order, poses) run only once the values they need were
// read without error, so one mistake is not reported three times.
#include "stewart/config/platform_config.hpp"

#include <cmath>
#include <filesystem>
#include <numbers>

#include "stewart/model/kinematics.hpp"

namespace stewart::config {

namespace {

constexpr double kMinJointDistance = 1e-6;  // [m] joints closer than this are "the same joint"

// A scalar of the schema: its table below [platform] ("" for [platform]
// itself), its key, its accepted range and where it lives in the description.
struct ScalarField {
  const char* table;
  const char* key;
  Range range;
  double& (*ref)(PlatformDescription&);
};

const ScalarField kScalars[] = {
    {"", "gravity", Range::non_negative(), [](PlatformDescription& d) -> double& { return d.mass.gravity; }},
    {"bodies.platform", "mass", Range::positive(),
     [](PlatformDescription& d) -> double& { return d.mass.platform.mass; }},
    {"bodies.upper_leg", "mass", Range::positive(), [](PlatformDescription& d) -> double& { return d.mass.upper.mass; }},
    {"bodies.upper_leg", "inertia_transverse", Range::non_negative(),
     [](PlatformDescription& d) -> double& { return d.mass.upper.inertia_transverse; }},
    {"bodies.upper_leg", "inertia_axial", Range::non_negative(),
     [](PlatformDescription& d) -> double& { return d.mass.upper.inertia_axial; }},
    {"bodies.upper_leg", "com_from_joint", Range::positive(),
     [](PlatformDescription& d) -> double& { return d.mass.upper.com_from_joint; }},
    {"bodies.lower_leg", "mass", Range::positive(), [](PlatformDescription& d) -> double& { return d.mass.lower.mass; }},
    {"bodies.lower_leg", "inertia_transverse", Range::non_negative(),
     [](PlatformDescription& d) -> double& { return d.mass.lower.inertia_transverse; }},
    {"bodies.lower_leg", "inertia_axial", Range::non_negative(),
     [](PlatformDescription& d) -> double& { return d.mass.lower.inertia_axial; }},
    {"bodies.lower_leg", "com_from_joint", Range::positive(),
     [](PlatformDescription& d) -> double& { return d.mass.lower.com_from_joint; }},
    {"legs", "hard_min", Range::positive(), [](PlatformDescription& d) -> double& { return d.limits.hard_min; }},
    {"legs", "soft_min", Range::positive(), [](PlatformDescription& d) -> double& { return d.limits.soft_min; }},
    {"legs", "soft_max", Range::positive(), [](PlatformDescription& d) -> double& { return d.limits.soft_max; }},
    {"legs", "hard_max", Range::positive(), [](PlatformDescription& d) -> double& { return d.limits.hard_max; }},
    {"actuator", "screw_lead", Range::positive(),
     [](PlatformDescription& d) -> double& { return d.actuator.screw_lead; }},
    {"actuator", "efficiency", Range::left_open(0.0, 1.0),
     [](PlatformDescription& d) -> double& { return d.actuator.efficiency; }},
    {"actuator", "rated_torque", Range::positive(),
     [](PlatformDescription& d) -> double& { return d.actuator.rated_torque; }},
    {"actuator", "peak_torque_ratio", Range::positive(),
     [](PlatformDescription& d) -> double& { return d.actuator.peak_torque_ratio; }},
    {"actuator", "counts_per_metre", Range::positive(),
     [](PlatformDescription& d) -> double& { return d.actuator.counts_per_metre; }},
};

// A problem found by the whole-description checks: which table below
// [platform], which key, what is wrong.
struct Issue {
  std::string table;
  std::string key;
  std::string message;
};

std::string fmt(double v) { return format_number(v); }

// Whether the joint keys are the explicit points or the circular form decides
// which key a geometry issue is reported on.
struct GeometryKeys {
  std::string base = "base_joints";
  std::string top = "top_joints";
};

void check_joints(const std::array<Vec3, kLegs>& p, const char* what, const std::string& key,
                  std::vector<Issue>& out) {
  bool coincident = false;
  for (int i = 0; i < kLegs; ++i) {
    for (int j = i + 1; j < kLegs; ++j) {
      const double dist = (p[static_cast<std::size_t>(i)] - p[static_cast<std::size_t>(j)]).norm();
      if (!(dist >= kMinJointDistance)) {
        coincident = true;
        out.push_back({"geometry", key,
                       std::string(what) + " joints of legs " + std::to_string(i + 1) + " and " +
                           std::to_string(j + 1) + " coincide (" + fmt(dist) + " m apart; must be >= " +
                           fmt(kMinJointDistance) + " m)"});
      }
    }
  }
  if (coincident) return;
  // Collinear: every point within kMinJointDistance of the line through the
  // first point and the point farthest from it.
  std::size_t far = 1;
  for (std::size_t i = 2; i < p.size(); ++i) {
    if ((p[i] - p[0]).norm() > (p[far] - p[0]).norm()) far = i;
  }
  const Vec3 dir = (p[far] - p[0]).normalized();
  double worst = 0.0;
  for (const Vec3& q : p) worst = std::max(worst, (q - p[0]).cross(dir).norm());
  if (!(worst >= kMinJointDistance)) {
    out.push_back({"geometry", key, std::string("all six ") + what + " joints lie on one line"});
  }
}

void check_pose(const PlatformDescription& d, const Pose& pose, const char* key, std::vector<Issue>& out) {
  const LegVec l = leg_lengths(d.geometry, pose);
  std::string bad;
  for (int i = 0; i < kLegs; ++i) {
    const double li = l(i);
    if (!(li >= d.limits.soft_min && li <= d.limits.soft_max)) {
      bad += (bad.empty() ? "" : ", ") + std::string("leg ") + std::to_string(i + 1) + " = " + fmt(li) + " m";
    }
  }
  if (!bad.empty()) {
    out.push_back({"poses", key,
                   "leg lengths outside the soft limits [" + fmt(d.limits.soft_min) + ", " +
                       fmt(d.limits.soft_max) + "] m: " + bad});
  }
}

// Checks among values that are each valid on their own. `have_*` say which
// groups were read without error (all true for a description built in code).
struct Have {
  bool geometry = true, limits = true, upper = true, lower = true, poses = true;
};

std::vector<Issue> cross_checks(const PlatformDescription& d, const Have& have, const GeometryKeys& gk) {
  std::vector<Issue> out;
  bool geometry_ok = have.geometry;
  if (have.geometry) {
    check_joints(d.geometry.base_joints, "base", gk.base, out);
    check_joints(d.geometry.top_joints, "top", gk.top, out);
    geometry_ok = out.empty();
  }
  const LegLimits& L = d.limits;
  bool limits_ok = have.limits;
  if (have.limits) {
    if (!(L.soft_min > L.hard_min)) {
      out.push_back({"legs", "soft_min", "must be > hard_min = " + fmt(L.hard_min) + ", got " + fmt(L.soft_min)});
      limits_ok = false;
    }
    if (!(L.soft_max > L.soft_min)) {
      out.push_back({"legs", "soft_max", "must be > soft_min = " + fmt(L.soft_min) + ", got " + fmt(L.soft_max)});
      limits_ok = false;
    }
    if (!(L.hard_max > L.soft_max)) {
      out.push_back({"legs", "hard_max", "must be > soft_max = " + fmt(L.soft_max) + ", got " + fmt(L.hard_max)});
      limits_ok = false;
    }
  }
  if (limits_ok) {
    // A leg body's centre of mass must lie on the leg for every length the end
    // stops allow, the shortest being hard_min.
    const auto com = [&](const LegBodyProps& b, const char* table) {
      if (!(b.com_from_joint < L.hard_min)) {
        out.push_back({table, "com_from_joint",
                       "must be < legs.hard_min = " + fmt(L.hard_min) + " (the shortest leg), got " +
                           fmt(b.com_from_joint)});
      }
    };
    if (have.upper) com(d.mass.upper, "bodies.upper_leg");
    if (have.lower) com(d.mass.lower, "bodies.lower_leg");
    if (geometry_ok && have.poses) {
      check_pose(d, d.neutral, "neutral", out);
      check_pose(d, d.park, "park", out);
    }
  }
  return out;
}

std::string full_key(const std::string& table, const std::string& key) {
  std::string s = "platform";
  if (!table.empty()) s += "." + table;
  if (!key.empty()) s += "." + key;
  return s;
}

std::array<Vec3, kLegs> points_from(const std::vector<std::vector<double>>& m) {
  std::array<Vec3, kLegs> p{};
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = Vec3(m[i][0], m[i][1], m[i][2]);
  return p;
}

// Circular form: joint i at radius r and angle a_i (degrees) in the plate's plane.
std::array<Vec3, kLegs> points_on_circle(double radius, const std::vector<double>& angles_deg) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  std::array<Vec3, kLegs> p{};
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double a = angles_deg[i] * kDeg;
    p[i] = Vec3(radius * std::cos(a), radius * std::sin(a), 0.0);
  }
  return p;
}

// Reads the geometry table in either form; false after any error.
bool read_geometry(const Table& g, PlatformDescription& d, GeometryKeys& gk) {
  if (!g.present()) return false;
  const bool explicit_form = g.has("base_joints") || g.has("top_joints");
  const bool circular_form =
      g.has("base_radius") || g.has("base_angles_deg") || g.has("top_radius") || g.has("top_angles_deg");
  if (explicit_form && circular_form) {
    g.error("", "gives both geometry forms; use either base_joints + top_joints or base_radius + "
                "base_angles_deg + top_radius + top_angles_deg");
    g.accept({"base_joints", "top_joints", "base_radius", "base_angles_deg", "top_radius", "top_angles_deg"});
    return false;
  }
  if (!explicit_form && !circular_form) {
    g.error("", "gives no geometry; expected either base_joints + top_joints (6 [x, y, z] points each) or "
                "base_radius + base_angles_deg + top_radius + top_angles_deg");
    return false;
  }
  if (explicit_form) {
    const auto base = g.required_matrix("base_joints", kLegs, 3);
    const auto top = g.required_matrix("top_joints", kLegs, 3);
    if (!base || !top) return false;
    d.geometry.base_joints = points_from(*base);
    d.geometry.top_joints = points_from(*top);
    return true;
  }
  gk.base = "base_angles_deg";
  gk.top = "top_angles_deg";
  const auto rb = g.required_double("base_radius", Range::positive());
  const auto ab = g.required_array("base_angles_deg", kLegs);
  const auto rt = g.required_double("top_radius", Range::positive());
  const auto at = g.required_array("top_angles_deg", kLegs);
  if (!rb || !ab || !rt || !at) return false;
  d.geometry.base_joints = points_on_circle(*rb, *ab);
  d.geometry.top_joints = points_on_circle(*rt, *at);
  return true;
}

LoadResult<PlatformDescription> finish(const Document& doc, ConfigErrors& errors) {
  LoadResult<PlatformDescription> r;
  auto value = read_platform(doc);
  doc.report_unknown_keys(false);
  errors.sort_by_line();
  if (errors.empty()) r.value = std::move(value);
  r.errors = errors.lines();
  return r;
}

}  // namespace

std::optional<PlatformDescription> read_platform(const Document& doc) {
  const std::size_t errors_before = doc.errors().size();
  const Table p = doc.root().required_table("platform");
  if (!p.present()) return std::nullopt;

  PlatformDescription d;
  d.name = p.required_string("name").value_or("");

  const Table geometry = p.required_table("geometry");
  const Table bodies = p.required_table("bodies");
  const auto table_of = [&](const std::string& name) -> Table {
    if (name.empty()) return p;
    if (name == "geometry") return geometry;
    if (name.starts_with("bodies.")) return bodies.required_table(name.substr(7));
    return p.required_table(name);
  };

  GeometryKeys gk;
  Have have;
  have.geometry = read_geometry(geometry, d, gk);

  for (const ScalarField& f : kScalars) {
    const auto v = table_of(f.table).required_double(f.key, f.range);
    if (v) {
      f.ref(d) = *v;
    } else {
      const std::string t = f.table;
      if (t == "legs") have.limits = false;
      if (t == "bodies.upper_leg") have.upper = false;
      if (t == "bodies.lower_leg") have.lower = false;
    }
  }
  if (const auto I = table_of("bodies.platform").required_array("inertia", 3, Range::positive())) {
    d.mass.platform.inertia = Vec3((*I)[0], (*I)[1], (*I)[2]);
  }

  const Table poses = p.required_table("poses");
  const auto neutral = poses.required_array("neutral", 6);
  const auto park = poses.required_array("park", 6);
  have.poses = neutral.has_value() && park.has_value();
  if (neutral) d.neutral = Pose{Vec3((*neutral)[0], (*neutral)[1], (*neutral)[2]), Vec3((*neutral)[3], (*neutral)[4], (*neutral)[5])};
  if (park) d.park = Pose{Vec3((*park)[0], (*park)[1], (*park)[2]), Vec3((*park)[3], (*park)[4], (*park)[5])};

  for (const Issue& i : cross_checks(d, have, gk)) table_of(i.table).error(i.key, i.message);

  if (doc.errors().size() != errors_before) return std::nullopt;
  return d;
}

LoadResult<PlatformDescription> load_platform(const std::string& path) {
  ConfigErrors errors;
  const Document doc = Document::load(path, errors);
  return finish(doc, errors);
}

LoadResult<PlatformDescription> parse_platform(std::string_view text, std::string source_name) {
  ConfigErrors errors;
  const Document doc = Document::parse(text, std::move(source_name), errors);
  return finish(doc, errors);
}

std::vector<std::string> check_platform(const PlatformDescription& description) {
  std::vector<std::string> out;
  PlatformDescription d = description;  // the field table hands out mutable references
  Have have;
  for (const ScalarField& f : kScalars) {
    const double v = f.ref(d);
    if (!std::isfinite(v) || !f.range.contains(v)) {
      out.push_back(full_key(f.table, f.key) + ": must be a finite number " + f.range.describe() + ", got " + fmt(v));
      const std::string t = f.table;
      if (t == "legs") have.limits = false;
      if (t == "bodies.upper_leg") have.upper = false;
      if (t == "bodies.lower_leg") have.lower = false;
    }
  }
  for (int k = 0; k < 3; ++k) {
    const double v = d.mass.platform.inertia(k);
    if (!(std::isfinite(v) && v > 0.0)) {
      out.push_back("platform.bodies.platform.inertia[" + std::to_string(k) + "]: must be a finite number > 0, got " +
                    fmt(v));
    }
  }
  const auto finite_points = [](const std::array<Vec3, kLegs>& p) {
    for (const Vec3& q : p) {
      if (!q.allFinite()) return false;
    }
    return true;
  };
  if (!finite_points(d.geometry.base_joints) || !finite_points(d.geometry.top_joints)) {
    out.push_back("platform.geometry: joint coordinates must be finite");
    have.geometry = false;
  }
  if (!d.neutral.as_vec().allFinite() || !d.park.as_vec().allFinite()) {
    out.push_back("platform.poses: pose values must be finite");
    have.poses = false;
  }
  for (const Issue& i : cross_checks(d, have, GeometryKeys{})) out.push_back(full_key(i.table, i.key) + ": " + i.message);
  return out;
}

std::optional<PlatformDescription> read_platform_or_file(const Document& doc, const std::string& base_dir,
                                                         ConfigErrors& included) {
  const Table root = doc.root();
  if (!root.has("platform_file")) {
    root.accept({"platform_file"});
    return read_platform(doc);
  }
  const std::size_t errors_before = doc.errors().size();
  const std::string file = root.optional_string("platform_file", "");
  if (root.has("platform")) {
    root.accept({"platform"});
    root.error("platform_file", "give either platform_file or a [platform] table, not both");
    return std::nullopt;
  }
  if (file.empty()) {
    if (doc.errors().size() == errors_before) {
      root.error("platform_file", "must name a platform file (relative to this file's directory)");
    }
    return std::nullopt;
  }
  std::filesystem::path p(file);
  if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
  const Document inc = Document::load(p.lexically_normal().string(), included);
  auto platform = read_platform(inc);
  inc.report_unknown_keys(false);
  included.sort_by_line();
  return included.empty() ? platform : std::nullopt;
}

}  // namespace stewart::config
