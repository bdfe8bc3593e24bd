// What the online identification found, kept across runs
// ([controller] identification_record, e.g. in the service's
// StateDirectory /var/lib/stewart): the platform's mass and centre of mass
// (control/payload.hpp) and each leg's Coulomb friction (control/friction.hpp).
// stewartd reads it at start -- the next run's identification starts from it
// -- and writes it at exit, reporting a change beyond [controller]
// identification_change since the record it read. Off the cyclic path.
#pragma once

#include <optional>
#include <string>

#include "stewart/model/types.hpp"

namespace stewart::runtime {

struct IdentificationRecord {
  double platform_mass = 0.0;         // [kg]
  Vec3 platform_com = Vec3::Zero();   // [m], platform frame
  LegVec friction = LegVec::Zero();   // [N] per leg
};

// The record at `path`; nullopt when there is none (`why` says so) or it is
// not one (`why` names the file, line and key: it is then ignored, and the
// configured values are used).
std::optional<IdentificationRecord> read_identification_record(const std::string& path, std::string& why);
// Writes it whole (a new file, fsync, renamed over the old). "" or why not.
std::string write_identification_record(const std::string& path, const IdentificationRecord& r);
// The change from `before` to `now` beyond `fraction` of the mass (or of
// the friction, per leg, beyond fraction x max(before, 100 N)), or a move of
// the centre of mass beyond fraction x 1 m, in words; "" within.
std::string describe_identification_change(const IdentificationRecord& before, const IdentificationRecord& now, double fraction);

}  // namespace stewart::runtime
