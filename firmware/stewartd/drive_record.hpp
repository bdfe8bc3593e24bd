// stewartd --drive-record FILE (sim backend): what each simulated drive
// received, cycle by cycle, as a CSV for the fault matrix's check of the
// HAL's output contract (tests/reliability/fault_matrix.py; the CAN rows
// read stewart-drive-sim --record-inputs instead):
//
//   t,leg,request,state,force,written
//   request  disable | enable | quick-stop | fault-reset (the request in force)
//   state    the drive's hal::DriveState once the cycle's command took effect
//   force    [N] the command
//   written  1: the loop wrote it this cycle; 0: it did not (a commanded
//            drive then got the last command again, hal/actuators.hpp)
//
// The loop side pushes one row per cycle into a lock-free ring (no
// allocation, no lock); a thread writes the file. A full ring drops rows and
// counts them: the record is then incomplete, and says so at the end.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

#include "stewart/host/handover.hpp"
#include "stewart/sim/sim_actuators.hpp"

namespace stewartd {

class DriveRecord final : public stewart::sim::DriveInputObserver {
 public:
  DriveRecord() = default;
  ~DriveRecord() override { stop(); }
  DriveRecord(const DriveRecord&) = delete;
  DriveRecord& operator=(const DriveRecord&) = delete;

  // Opens the file and starts the writer; "" or why not.
  std::string open(const std::string& path);
  void on_cycle(double plant_time, const std::array<stewart::sim::DriveInput, stewart::kLegs>& in) noexcept override;
  // Drains the ring, writes "# dropped N" when rows were lost, closes.
  void stop();
  std::uint64_t dropped() const noexcept { return dropped_.load(); }

 private:
  struct Row {
    double t = 0.0;
    std::array<stewart::sim::DriveInput, stewart::kLegs> in{};
  };
  void drain();
  void write(const Row& r);

  std::unique_ptr<stewart::host::SpscRing<Row, 1u << 15>> ring_ = std::make_unique<stewart::host::SpscRing<Row, 1u << 15>>();
  std::FILE* f_ = nullptr;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace stewartd
