// Name -> controller, with gain validation. Runs at configure time only.
#include "stewart/control/factory.hpp"

namespace stewart::control {
namespace {

std::string join(std::string_view law, const std::vector<GainIssue>& issues) {
  std::string out = std::string(law) + ": invalid gains:";
  for (const GainIssue& i : issues) out += "\n  " + to_string(i);
  return out;
}

}  // namespace

const std::vector<std::string>& controller_names() {
  static const std::vector<std::string> names{"proposed", "proposed-paper", "sun", "pid", "as"};
  return names;
}

const char* default_feedforward(std::string_view name) noexcept { return name == "proposed" ? "model" : "decentralised"; }

ControllerGains default_gains(std::string_view name) {
  ControllerGains g;
  if (name == "proposed-paper") g.proposed = proposed_paper_gains();
  if (name == "sun") g.proposed = sun_gains();
  return g;
}

MakeResult make_controller(std::string_view name, const ControllerGains& gains, const stewart::Dynamics* dynamics) {
  MakeResult r;
  if (name == "proposed" || name == "proposed-paper" || name == "sun") {
    const auto issues = validate(gains.proposed);
    if (!issues.empty()) {
      r.error = join(name, issues);
      return r;
    }
    // The stored name must outlive the controller: take it from the static list.
    const char* stored = name == "proposed" ? "proposed" : (name == "sun" ? "sun" : "proposed-paper");
    r.controller = std::make_unique<ProposedController>(gains.proposed, stored);
    return r;
  }
  if (name == "pid") {
    const auto issues = validate(gains.pid);
    if (!issues.empty()) {
      r.error = join(name, issues);
      return r;
    }
    r.controller = std::make_unique<PidController>(gains.pid);
    return r;
  }
  if (name == "as") {
    if (dynamics == nullptr) {
      r.error = "as: the A-S law is model based and needs the platform dynamics (none given)";
      return r;
    }
    const auto issues = validate(gains.as);
    if (!issues.empty()) {
      r.error = join(name, issues);
      return r;
    }
    r.controller = std::make_unique<AsController>(*dynamics, gains.as);
    return r;
  }
  r.error = "unknown controller '" + std::string(name) + "'; accepted: ";
  for (std::size_t i = 0; i < controller_names().size(); ++i) {
    r.error += (i ? ", " : "") + controller_names()[i];
  }
  return r;
}

MakeResult make_controller(std::string_view name, const stewart::Dynamics* dynamics) {
  return make_controller(name, default_gains(name), dynamics);
}

}  // namespace stewart::control
