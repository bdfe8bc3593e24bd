// stewartd --drive-record (see drive_record.hpp).
#include "drive_record.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>

namespace stewartd {

namespace {
const char* name(stewart::sim::DriveRequest r) {
  switch (r) {
    case stewart::sim::DriveRequest::kDisable: return "disable";
    case stewart::sim::DriveRequest::kEnable: return "enable";
    case stewart::sim::DriveRequest::kQuickStop: return "quick-stop";
    case stewart::sim::DriveRequest::kFaultReset: return "fault-reset";
  }
  return "?";
}
}  // namespace

std::string DriveRecord::open(const std::string& path) {
  f_ = std::fopen(path.c_str(), "w");
  if (f_ == nullptr) return path + ": " + std::strerror(errno);
  std::setvbuf(f_, nullptr, _IOFBF, 1 << 20);
  std::fputs("t,leg,request,state,force,written\n", f_);
  thread_ = std::thread([this] {
    while (!stop_.load(std::memory_order_acquire)) {
      drain();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  return {};
}

void DriveRecord::on_cycle(double plant_time, const std::array<stewart::sim::DriveInput, stewart::kLegs>& in) noexcept {
  if (f_ == nullptr) return;
  if (!ring_->push(Row{plant_time, in})) dropped_.fetch_add(1, std::memory_order_relaxed);
}

void DriveRecord::write(const Row& r) {
  for (int i = 0; i < stewart::kLegs; ++i) {
    const stewart::sim::DriveInput& d = r.in[static_cast<std::size_t>(i)];
    std::fprintf(f_, "%.6f,%d,%s,%s,%.3f,%d\n", r.t, i + 1, name(d.request), stewart::hal::to_string(d.state), d.force,
                 d.written ? 1 : 0);
  }
}

void DriveRecord::drain() {
  Row r;
  while (ring_->pop(r)) write(r);
}

void DriveRecord::stop() {
  if (f_ == nullptr) return;
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  drain();
  if (dropped_.load() > 0) std::fprintf(f_, "# dropped %llu cycles (the writer fell behind)\n", static_cast<unsigned long long>(dropped_.load()));
  std::fclose(f_);
  f_ = nullptr;
}

}  // namespace stewartd
