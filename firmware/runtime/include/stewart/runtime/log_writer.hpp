// The log writer: a non-real-time thread that drains the LogRing and writes
// one CSV line per record, so the control loop never formats or does I/O.
//
// File layout: a header row (log_csv_header()), one row per record, and on
// stop() a last line "# records=N dropped=M". Rows carry the ring's sequence
// numbers; a gap is a dropped record. The file is flushed every
// flush_period, so a crash loses at most that much; stop() (also run by the
// destructor) drains everything still in the ring before the footer.
//
// Shutdown contract: signals only set a flag; the loop parks and stops
// pushing; then the main thread calls stop(). Every record pushed before
// stop() is called (in the happens-before sense: the producer thread joined,
// or its last push ordered before an atomic the main thread read) is in the
// file. stop() is not async-signal-safe and must not be called from a
// signal handler.
//
// The writer shares nothing with the producer but the ring: no locks, no
// condition variable; when the ring is empty the thread sleeps idle_sleep.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "stewart/runtime/log_record.hpp"
#include "stewart/runtime/log_ring.hpp"

namespace stewart::runtime {

struct LogWriterOptions {
  double flush_period = 0.1;          // fflush at least this often while records arrive [s]
  double idle_sleep = 0.002;          // sleep when the ring is empty [s]
  std::size_t buffer_bytes = 1 << 20; // stdio buffer of the file
  std::size_t batch = 256;            // records taken from the ring at a time
};

// What stop() reports: rows in the file, records the ring dropped, and the
// first I/O error ("" = none).
struct LogSummary {
  std::uint64_t records = 0;
  std::uint64_t dropped = 0;
  std::string error;
};

// "seq,t,state,fault,fault_leg,overruns,X,...,cycle_us,refusals,refusal,safety_open,safety_unknown,safety_outputs" (no newline).
std::string log_csv_header();
// Formats rec as one CSV row with '\n' into out; returns its length, or 0 when
// out is too small (kLogRowMaxChars always suffices). Doubles are written in
// shortest round-trip form. Allocation-free.
inline constexpr std::size_t kLogRowMaxChars = 4096;
std::size_t format_log_row(const LogRecord& rec, std::span<char> out) noexcept;

class LogWriter {
 public:
  explicit LogWriter(LogRing& ring, LogWriterOptions opt = {});
  ~LogWriter();  // stop()
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  // Creates (truncates) path, writes the header and starts the thread.
  // Returns "" on success, else "<path>: cannot open for writing: <errno text>"
  // (or a message saying the writer is already open). Call it at configure
  // time, never from the loop.
  [[nodiscard]] std::string open(const std::string& path);
  bool is_open() const noexcept { return thread_.joinable(); }

  // Drains the ring, writes the footer, closes the file and joins the thread.
  // Idempotent: later calls return the same summary.
  LogSummary stop();

  // Rows written so far (any thread).
  std::uint64_t records_written() const noexcept { return written_.load(std::memory_order_relaxed); }

 private:
  void run();
  void write_row(const LogRecord& rec);
  void note_error(const char* what, int err);

  LogRing& ring_;
  LogWriterOptions opt_;
  std::string path_;
  std::FILE* file_ = nullptr;
  std::unique_ptr<char[]> file_buffer_;
  std::vector<LogRecord> batch_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> written_{0};
  std::string error_;  // writer thread only until joined
  bool unflushed_ = false;
  bool stopped_ = false;
  LogSummary summary_;
};

}  // namespace stewart::runtime
