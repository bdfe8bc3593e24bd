// Builds a controller from its name and gains, off the real-time path (it
// allocates). Names:
//   "proposed"        the paper's law with the firmware-default gains (or yours)
//   "proposed-paper"  the paper's law with Table 1's gains
//   "sun"             Sun et al. 2006 fixed-gain law (Remark 10)
//   "pid"             independent-joint PID baseline
//   "as"              model-based A-S baseline (needs a Dynamics)
// Usage for a config loader: gains = default_gains(name); override fields from
// the file; result = make_controller(name, gains, &dynamics).
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "stewart/control/adaptive_sync.hpp"
#include "stewart/control/controller.hpp"
#include "stewart/control/pid.hpp"
#include "stewart/control/proposed.hpp"

namespace stewart::control {

// The gains of every law; make_controller uses the one the name selects.
struct ControllerGains {
  ProposedGains proposed = proposed_default_gains();
  PidGains pid;
  AsGains as;
};

// The accepted names, in the order above.
const std::vector<std::string>& controller_names();

// Defaults for a name: "proposed-paper" and "sun" set .proposed to their
// presets; other fields keep their defaults. Unknown names give the defaults.
ControllerGains default_gains(std::string_view name);

// The feedforward a law runs with unless [controller] feedforward says
// otherwise: "model" (the platform's inverse dynamics of the reference,
// step.hpp) for the default law, "proposed", whose tracking the sweep shows
// it improves in every cell; "decentralised" for the published presets
// (proposed-paper, sun: the paper's own), the PID baseline and A-S (whose
// model is its own).
const char* default_feedforward(std::string_view name) noexcept;

struct MakeResult {
  std::unique_ptr<Controller> controller;  // null on error
  std::string error;                       // why, when controller is null
  explicit operator bool() const noexcept { return controller != nullptr; }
};

// Validates the selected gains. dynamics is needed for "as" only (copied).
MakeResult make_controller(std::string_view name, const ControllerGains& gains,
                           const stewart::Dynamics* dynamics = nullptr);
// Same with default_gains(name).
MakeResult make_controller(std::string_view name, const stewart::Dynamics* dynamics = nullptr);

}  // namespace stewart::control
