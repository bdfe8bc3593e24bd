#include "stewart/host/string_filter.hpp"

#include <string>

#include "stewart/cueing/washout.hpp"
#include "stewart/model/kinematics.hpp"

namespace stewart::host {

namespace {

OutputFormat format_of(const runtime::StringHostConfig& s) {
  OutputFormat f;
  std::string why;
  // The loader checked it; a format that does not parse here leaves the
  // default (one that never matches: no axes, so no frame is ever taken).
  if (!parse_output_format(s.format, s.encoding == "decimal" ? OutputFormat::Encoding::kDecimal : OutputFormat::Encoding::kBinary,
                           s.bits, f, why))
    f = OutputFormat{};
  return f;
}

}  // namespace

StringFilter::StringFilter(const runtime::RuntimeConfig& cfg) noexcept
    : format_(format_of(cfg.host.string)),
      parser_(format_),
      engage_first_frame_(cfg.host.string.engage == "first-frame"),
      allow_(cfg.host.allow_parsed),
      geometry_(cfg.platform.geometry),
      envelope_(host_envelope(cfg)),
      neutral_(cfg.platform.neutral),
      last_pose_(cfg.platform.neutral),
      stream_timeout_ns_(static_cast<std::int64_t>(cfg.watchdog.reference_timeout * 1e9)) {
  const runtime::StringHostConfig& s = cfg.host.string;
  full_scale_ = static_cast<double>((std::uint64_t{1} << format_.bits) - 1);
  for (std::size_t k = 0; k < 6; ++k) {
    target_[k] = -1;
    if (k < s.axes.size()) {
      const std::string& a = s.axes[k];
      static constexpr const char* kDof[] = {"surge", "sway", "heave", "roll", "pitch", "yaw"};
      for (int i = 0; i < 6; ++i) {
        if (a == kDof[i]) target_[k] = i;
        if (a == "leg" + std::to_string(i + 1)) {
          target_[k] = i;
          legs_mode_ = true;
        }
      }
    }
    // An axis the format lacks drives nothing (its DOF stays at neutral).
    if ((format_.axes & (1u << k)) == 0) target_[k] = -1;
    min_[k] = k < s.min.size() ? s.min[k] : 0.0;
    max_[k] = k < s.max.size() ? s.max[k] : 0.0;
  }
}

bool StringFilter::datagram(std::span<const std::uint8_t> bytes, std::uint32_t source, std::int64_t arrival_ns,
                            Setpoint& out) noexcept {
  counters_.received.fetch_add(1, std::memory_order_relaxed);
  if (!allow_.allows(source)) {
    counters_.not_allowed.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  parser_.reset();
  std::array<std::uint32_t, 6> raw{};
  bool got = false;
  std::array<std::uint32_t, 6> last{};
  for (const std::uint8_t b : bytes) {
    if (parser_.feed(b, raw)) {
      last = raw;
      got = true;
    }
  }
  parser_.reset();
  if (!got) {
    counters_.no_frame.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  return frame(last, arrival_ns, out);
}

bool StringFilter::byte(std::uint8_t b, std::int64_t arrival_ns, Setpoint& out) noexcept {
  counters_.received.fetch_add(1, std::memory_order_relaxed);
  std::array<std::uint32_t, 6> raw{};
  if (!parser_.feed(b, raw)) return false;
  return frame(raw, arrival_ns, out);
}

bool StringFilter::frame(const std::array<std::uint32_t, 6>& raw, std::int64_t arrival_ns, Setpoint& out) noexcept {
  std::array<double, 6> v{};
  for (std::size_t k = 0; k < 6; ++k)
    if (target_[k] >= 0) v[k] = min_[k] + (max_[k] - min_[k]) * static_cast<double>(raw[k]) / full_scale_;
  Pose pose = neutral_;
  if (legs_mode_) {
    LegVec l;
    for (std::size_t k = 0; k < 6; ++k)
      if (target_[k] >= 0) l[target_[k]] = v[k];
    const FkResult fk = forward_kinematics(geometry_, l, last_pose_);
    if (!fk.ok()) {
      counters_.no_pose.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    pose = fk.pose;
  } else {
    for (std::size_t k = 0; k < 6; ++k) {
      const int t = target_[k];
      if (t < 0) continue;
      if (t < 3)
        pose.position[t] += v[k];
      else
        pose.angles[t - 3] += v[k];
    }
  }
  // Into the envelope, toward neutral along the frame's own direction.
  if (scale_pose_into_envelope(geometry_, envelope_, pose)) {
    counters_.scaled.fetch_add(1, std::memory_order_relaxed);
  }
  out = Setpoint{};
  out.arrival_ns = arrival_ns;
  out.host_time_ns = arrival_ns;  // the frames carry no time of their own
  out.has_pose = true;
  out.new_stream = !have_setpoint_ || arrival_ns - newest_arrival_ns_ > stream_timeout_ns_;
  if (out.new_stream && engage_first_frame_) {
    out.command = Command::kEngage;
    counters_.engages.fetch_add(1, std::memory_order_relaxed);
  }
  for (int i = 0; i < 3; ++i) {
    out.pose[static_cast<std::size_t>(i)] = pose.position[i];
    out.pose[static_cast<std::size_t>(i + 3)] = pose.angles[i];
  }
  newest_arrival_ns_ = arrival_ns;
  have_setpoint_ = true;
  last_pose_ = pose;
  counters_.accepted_setpoints.fetch_add(1, std::memory_order_relaxed);
  return true;
}

}  // namespace stewart::host
