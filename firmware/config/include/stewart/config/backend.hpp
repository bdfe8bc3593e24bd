// What a backend's configuration tells the rest of the firmware, and how a
// backend reads its own tables. stewartd's file has one section per backend
// ([sim]: sim_hal, [can]: drivers/drives); each backend implements a
// BackendSection in its own folder, and the composition root
// (firmware/stewartd) hands the runtime's loader one section per backend it
// links. The runtime reads [backend] type and its own tables and learns of a
// backend only through this interface: it includes no backend header
// (tests/architecture checks it).
//
// Start-up code only: sections allocate and report errors as text.
#pragma once

#include <string>
#include <string_view>

#include "stewart/config/reader.hpp"
#include "stewart/model/platform.hpp"

namespace stewart::config {

// How feedback reaches the control law on a backend: what the default law's
// gains are derived for (stewart/control/tuning.hpp).
struct FeedbackTraits {
  int delay_cycles = 1;               // the default of [controller] feedback_delay_cycles
  bool velocity_estimated = false;    // velocity from positions (an alpha-beta observer), not measured
  double observer_bandwidth_hz = 0.0; // that observer's bandwidth [Hz]; 0 = the loop rate / 4
  double velocity_noise = 0.0;        // [m/s RMS] of a measured velocity sample (0: not known)
  double position_noise = 0.0;        // [m RMS] of a position sample (0: not known)
};

// What a section may check its values against: read before the backends.
struct BackendContext {
  const PlatformDescription& platform;  // [platform] as read (the defaults when it had errors)
  double rate_hz;                       // [loop] rate_hz as read
  bool selected;                        // [backend] type names this backend
  std::string base_dir = {};            // the configuration file's directory (for the files it names)
};

// One backend's tables of the configuration file. read() runs for every
// backend whatever [backend] type selects (a mistake in a table is reported
// whichever backend runs today), before the unknown keys are reported.
class BackendSection {
 public:
  virtual ~BackendSection() = default;
  // Its name in [backend] type ("sim", "can").
  virtual std::string_view type() const noexcept = 0;
  // Reads its tables (every key optional) into the configuration it was made
  // for; errors go to doc.errors().
  virtual void read(const Document& doc, const BackendContext& context) = 0;
  virtual FeedbackTraits feedback() const = 0;
  // Its tables as TOML that read() reads back to the same values, every key
  // written out (stewartd --check-config); each table starts with "\n[".
  virtual std::string describe(const PlatformDescription& platform) const = 0;
};

}  // namespace stewart::config
