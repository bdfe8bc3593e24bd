// The identification's record across runs (see identification_record.hpp).
#include "stewart/runtime/identification_record.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "stewart/config/reader.hpp"
#include "stewart/runtime/brake_test.hpp"

namespace stewart::runtime {

std::optional<IdentificationRecord> read_identification_record(const std::string& path, std::string& why) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    why = path + ": no identification record yet (stewartd writes it at exit)";
    return std::nullopt;
  }
  std::ostringstream text;
  text << in.rdbuf();
  config::ConfigErrors errors;
  const config::Document doc = config::Document::parse(text.str(), path, errors);
  IdentificationRecord r;
  if (doc.ok()) {
    const config::Table t = doc.root();
    r.platform_mass = t.required_double("platform_mass", config::Range::positive()).value_or(0.0);
    if (const auto c = t.required_array("platform_com", 3, config::Range::closed(-5.0, 5.0)))
      r.platform_com = Vec3((*c)[0], (*c)[1], (*c)[2]);
    if (const auto f = t.required_array("friction", kLegs, config::Range::closed(0.0, 1e5)))
      for (int i = 0; i < kLegs; ++i) r.friction[i] = (*f)[static_cast<std::size_t>(i)];
    t.accept({"written_by"});
    doc.report_unknown_keys(true);
  }
  if (!errors.empty()) {
    why = errors.lines().front() + " (the record is ignored: the configured values are used)";
    return std::nullopt;
  }
  why.clear();
  return r;
}

std::string write_identification_record(const std::string& path, const IdentificationRecord& r) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "# What stewartd's online identification found, written at its exit; the next run starts from it.\n"
                "written_by = \"stewartd\"\n"
                "platform_mass = %.6g     # [kg]\n"
                "platform_com = [%.6g, %.6g, %.6g]     # [m], platform frame\n"
                "friction = [%.6g, %.6g, %.6g, %.6g, %.6g, %.6g]     # [N] per leg, Coulomb\n",
                r.platform_mass, r.platform_com.x() + 0.0, r.platform_com.y() + 0.0, r.platform_com.z() + 0.0, r.friction[0],
                r.friction[1], r.friction[2], r.friction[3], r.friction[4], r.friction[5]);
  return write_brake_test_file(path, buf);
}

std::string describe_identification_change(const IdentificationRecord& before, const IdentificationRecord& now, double fraction) {
  std::string out;
  char buf[256];
  const auto add = [&](const char* text) { out += (out.empty() ? "" : "; ") + std::string(text); };
  if (before.platform_mass > 0.0 && std::abs(now.platform_mass / before.platform_mass - 1.0) > fraction) {
    std::snprintf(buf, sizeof buf, "platform mass %.1f -> %.1f kg (%+.1f %%)", before.platform_mass, now.platform_mass,
                  100.0 * (now.platform_mass / before.platform_mass - 1.0));
    add(buf);
  }
  if ((now.platform_com - before.platform_com).norm() > fraction * 1.0) {
    std::snprintf(buf, sizeof buf, "centre of mass moved %.0f mm", 1e3 * (now.platform_com - before.platform_com).norm());
    add(buf);
  }
  for (int i = 0; i < kLegs; ++i)
    if (std::abs(now.friction[i] - before.friction[i]) > fraction * std::max(before.friction[i], 100.0)) {
      std::snprintf(buf, sizeof buf, "leg %d friction %.0f -> %.0f N", i + 1, before.friction[i], now.friction[i]);
      add(buf);
    }
  return out;
}

}  // namespace stewart::runtime
