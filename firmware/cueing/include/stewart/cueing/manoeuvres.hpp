// Synthetic vehicle manoeuvres, as a host in MDA mode would send them: what
// the occupant should feel (specific force, angular rate) against time. Used
// by stewart-washout (the washout's figures) and stewartctl --protocol moog
// mda (a host streaming them). Pure.
#pragma once

#include <span>
#include <string_view>

#include "stewart/cueing/washout.hpp"

namespace stewart::cueing {

struct Manoeuvre {
  const char* name;      // "braking", "turn", "runway"
  const char* title;     // one line for figures and messages
  double duration;       // [s]
  CueInput (*input)(double t);  // at time t [s] from the start
};

// braking: -4 m/s^2 from 1 s to 9 s; turn: a coordinated turn at 15 m/s
// (yaw rate 0.2 rad/s, lateral 3 m/s^2) from 2 s to 14 s; runway: a take-off
// roll, 2.5 m/s^2 forward from 1 s with a 3 m/s^2 bump every 1.5 s.
std::span<const Manoeuvre> manoeuvres() noexcept;
// nullptr when there is no manoeuvre of that name.
const Manoeuvre* find_manoeuvre(std::string_view name) noexcept;

}  // namespace stewart::cueing
