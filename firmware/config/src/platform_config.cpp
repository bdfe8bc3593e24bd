// [platform] loader: the schema (which keys, which ranges) is written once, in
// the field tables below, and used both to read a file and to check a
// description built in code (check_platform). The checks that involve several
// values (joints, limit order, poses) run only once the values they need were
// read without error, so one mistake is not reported three times.
#include "stewart/config/platform_config.hpp"

#include <cmath>
#include <filesystem>
#include <span>
#include <numbers>

#include "stewart/config/section.hpp"
#include "stewart/config/toml_writer.hpp"
#include "stewart/model/kinematics.hpp"

namespace stewart::config {

namespace {

constexpr double kMinJointDistance = 1e-6;  // [m] joints closer than this are "the same joint"

// The key lists of the schema. Every key of [platform] is required; the
// geometry (two forms) is read by hand in read_geometry().
const Key<PlatformDescription> kPlatform[] = {
    {"name", &PlatformDescription::name, {}, 0, 0, "", "free text, shown by the tools", false, false, true},
};
const Key<MassProps> kGravity[] = {
    {"gravity", &MassProps::gravity, Range::non_negative(), 0, 0, "[m/s^2]", "along -Z of the world frame", false,
     false, true},
};
const Key<RigidBodyProps> kPlatformBody[] = {
    {"mass", &RigidBodyProps::mass, Range::positive(), 0, 0, "[kg]", "the moving plate", false, false, true},
    {"inertia", &RigidBodyProps::inertia, Range::positive(), 0, 0, "[kg m^2]",
     "principal moments about the centre of mass", false, false, true},
    {"com", &RigidBodyProps::com, Range::closed(-5.0, 5.0), 0, 0, "[m]",
     "the centre of mass in the platform frame (default the platform origin)"},
};
// One list for both leg bodies.
const Key<LegBodyProps> kLegBody[] = {
    {"mass", &LegBodyProps::mass, Range::positive(), 0, 0, "[kg]", "", false, false, true},
    {"inertia_transverse", &LegBodyProps::inertia_transverse, Range::non_negative(), 0, 0, "[kg m^2]",
     "about the centre of mass, perpendicular to the leg", false, false, true},
    {"inertia_axial", &LegBodyProps::inertia_axial, Range::non_negative(), 0, 0, "[kg m^2]",
     "about the leg axis, unused by the dynamics", false, false, true},
    {"com_from_joint", &LegBodyProps::com_from_joint, Range::positive(), 0, 0, "[m]",
     "from the body's joint along the leg, < legs.hard_min", false, false, true},
};
const Key<LegLimits> kLegLimits[] = {
    {"hard_min", &LegLimits::hard_min, Range::positive(), 0, 0, "[m]", "lower end stop", false, false, true},
    {"soft_min", &LegLimits::soft_min, Range::positive(), 0, 0, "[m]", "> hard_min", false, false, true},
    {"soft_max", &LegLimits::soft_max, Range::positive(), 0, 0, "[m]", "> soft_min", false, false, true},
    {"hard_max", &LegLimits::hard_max, Range::positive(), 0, 0, "[m]", "upper end stop, > soft_max", false, false,
     true},
};
const Key<ActuatorProps> kActuator[] = {
    {"screw_lead", &ActuatorProps::screw_lead, Range::positive(), 0, 0, "[m/rev]", "", false, false, true},
    {"efficiency", &ActuatorProps::efficiency, Range::left_open(0.0, 1.0), 0, 0, "[-]", "", false, false, true},
    {"rated_torque", &ActuatorProps::rated_torque, Range::positive(), 0, 0, "[N m]", "0x6076 holds it in mN m",
     false, false, true},
    {"peak_torque_ratio", &ActuatorProps::peak_torque_ratio, Range::positive(), 0, 0, "[-]", "peak / rated", false,
     false, true},
    {"counts_per_metre", &ActuatorProps::counts_per_metre, Range::positive(), 0, 0, "[1/m]",
     "encoder counts per metre of stroke", false, false, true},
};
// [platform.poses], read into six numbers each.
struct Poses {
  Six neutral = Six::Zero();
  Six park = Six::Zero();
};
const Key<Poses> kPoses[] = {
    {"neutral", &Poses::neutral, {}, 0, 0, "[m, rad]", "X, Y, Z, alpha, beta, gamma", false, false, true},
    {"park", &Poses::park, {}, 0, 0, "[m, rad]", "where the brakes hold the platform at rest", false, false, true},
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
  read_keys<PlatformDescription>(p, d, kPlatform);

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
  read_keys<MassProps>(p, d.mass, kGravity);
  read_keys<RigidBodyProps>(table_of("bodies.platform"), d.mass.platform, kPlatformBody);
  have.upper = read_keys<LegBodyProps>(table_of("bodies.upper_leg"), d.mass.upper, kLegBody);
  have.lower = read_keys<LegBodyProps>(table_of("bodies.lower_leg"), d.mass.lower, kLegBody);
  have.limits = read_keys<LegLimits>(table_of("legs"), d.limits, kLegLimits);
  read_keys<ActuatorProps>(table_of("actuator"), d.actuator, kActuator);

  Poses poses;
  have.poses = read_keys<Poses>(table_of("poses"), poses, kPoses);
  d.neutral = Pose::from_vec(poses.neutral);
  d.park = Pose::from_vec(poses.park);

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
  const PlatformDescription& d = description;
  Have have;
  const auto check = [&out]<typename S>(const S& s, std::span<const Key<S>> keys, const char* prefix) {
    const std::size_t before = out.size();
    check_keys<S>(s, keys, prefix, out);
    return out.size() == before;
  };
  check.operator()<MassProps>(d.mass, kGravity, "platform");
  check.operator()<RigidBodyProps>(d.mass.platform, kPlatformBody, "platform.bodies.platform");
  have.upper = check.operator()<LegBodyProps>(d.mass.upper, kLegBody, "platform.bodies.upper_leg");
  have.lower = check.operator()<LegBodyProps>(d.mass.lower, kLegBody, "platform.bodies.lower_leg");
  have.limits = check.operator()<LegLimits>(d.limits, kLegLimits, "platform.legs");
  check.operator()<ActuatorProps>(d.actuator, kActuator, "platform.actuator");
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

namespace {

std::string points_toml(const std::array<Vec3, kLegs>& p) {
  std::string s = "[\n";
  for (std::size_t i = 0; i < p.size(); ++i) s += "  " + toml_array(p[i]) + ",  # leg " + std::to_string(i + 1) + "\n";
  return s + "]";
}

}  // namespace

std::string describe_platform(const PlatformDescription& d,
                              const std::function<void(TomlWriter&, std::string_view table)>& after_table) {
  TomlWriter o;
  const auto end = [&](std::string_view table) {
    if (after_table) after_table(o, table);
  };
  o.table("platform");
  describe_keys<PlatformDescription>(o, d, kPlatform);
  describe_keys<MassProps>(o, d.mass, kGravity);
  end("platform");
  o.table("platform.geometry");
  o.kv("base_joints", points_toml(d.geometry.base_joints));
  o.kv("top_joints", points_toml(d.geometry.top_joints));
  end("platform.geometry");
  o.table("platform.bodies.platform");
  describe_keys<RigidBodyProps>(o, d.mass.platform, kPlatformBody);
  end("platform.bodies.platform");
  o.table("platform.bodies.upper_leg");
  describe_keys<LegBodyProps>(o, d.mass.upper, kLegBody);
  end("platform.bodies.upper_leg");
  o.table("platform.bodies.lower_leg");
  describe_keys<LegBodyProps>(o, d.mass.lower, kLegBody);
  end("platform.bodies.lower_leg");
  o.table("platform.legs");
  describe_keys<LegLimits>(o, d.limits, kLegLimits);
  end("platform.legs");
  o.table("platform.actuator");
  describe_keys<ActuatorProps>(o, d.actuator, kActuator);
  end("platform.actuator");
  o.table("platform.poses");
  const Poses poses{d.neutral.as_vec(), d.park.as_vec()};
  describe_keys<Poses>(o, poses, kPoses);
  end("platform.poses");
  return o.take();
}

std::vector<KeyDoc> documented_platform_keys() {
  std::vector<KeyDoc> out;
  add_docs<PlatformDescription>(out, "platform", kPlatform);
  add_docs<MassProps>(out, "platform", kGravity);
  add_docs<RigidBodyProps>(out, "platform.bodies.platform", kPlatformBody);
  add_docs<LegBodyProps>(out, "platform.bodies.upper_leg", kLegBody);
  add_docs<LegBodyProps>(out, "platform.bodies.lower_leg", kLegBody);
  add_docs<LegLimits>(out, "platform.legs", kLegLimits);
  add_docs<ActuatorProps>(out, "platform.actuator", kActuator);
  add_docs<Poses>(out, "platform.poses", kPoses);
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
