// The CSV log writer thread (see log_writer.hpp): drains the ring in
// batches, formats rows with std::to_chars, flushes periodically.
#include "stewart/runtime/log_writer.hpp"

#include "stewart/runtime/commands.hpp"

#include <pthread.h>
#include <sched.h>

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstring>

#include "stewart/runtime/faults.hpp"

namespace stewart::runtime {
namespace {

// Column groups of six, in record order; the names follow the scenario logs.
constexpr const char* kPoseNames[6] = {"X", "Y", "Z", "alpha", "beta", "gamma"};
constexpr const char* kLegGroups[] = {"q", "qd", "qdot", "dq", "eps", "tau", "Kr", "DG", "KG"};

class RowBuilder {
 public:
  explicit RowBuilder(std::span<char> out) noexcept : p_(out.data()), end_(out.data() + out.size()) {}
  void text(const char* s) noexcept {
    const std::size_t n = std::strlen(s);
    if (ok_ && static_cast<std::size_t>(end_ - p_) >= n) {
      std::memcpy(p_, s, n);
      p_ += n;
    } else {
      ok_ = false;
    }
  }
  void ch(char c) noexcept {
    if (ok_ && p_ < end_) *p_++ = c;
    else ok_ = false;
  }
  template <class T>
  void num(T v) noexcept {
    if (!ok_) return;
    const auto r = std::to_chars(p_, end_, v);
    if (r.ec != std::errc{}) ok_ = false;
    else p_ = r.ptr;
  }
  void six(const std::array<double, 6>& a) noexcept {
    for (double v : a) {
      ch(',');
      num(v);
    }
  }
  std::size_t finish(const char* begin) noexcept { return ok_ ? static_cast<std::size_t>(p_ - begin) : 0; }

 private:
  char* p_;
  char* end_;
  bool ok_ = true;
};

}  // namespace

std::string log_csv_header() {
  std::string h = "seq,t,state,fault,fault_leg,overruns";
  for (const char* n : kPoseNames) (h += ',') += n;
  for (const char* n : kPoseNames) ((h += ',') += n) += 'd';
  for (const char* g : kLegGroups)
    for (int i = 1; i <= 6; ++i) ((h += ',') += g) += std::to_string(i);
  h += ",cycle_us,refusals,refusal,safety_open,safety_unknown,safety_outputs";
  return h;
}

std::size_t format_log_row(const LogRecord& rec, std::span<char> out) noexcept {
  RowBuilder b(out);
  b.num(rec.sequence);
  b.ch(',');
  b.num(rec.t);
  b.ch(',');
  b.text(to_string(rec.state));
  b.ch(',');
  b.text(to_string(static_cast<Fault>(rec.fault)));
  b.ch(',');
  b.num(static_cast<int>(rec.fault_leg));
  b.ch(',');
  b.num(rec.overruns);
  b.six(rec.pose);
  b.six(rec.pose_ref);
  b.six(rec.q);
  b.six(rec.q_ref);
  b.six(rec.qdot);
  b.six(rec.dq);
  b.six(rec.eps);
  b.six(rec.tau);
  b.six(rec.kr);
  b.six(rec.dg);
  b.six(rec.bias);
  b.ch(',');
  b.num(rec.cycle_us);
  b.ch(',');
  b.num(rec.refusals);
  b.ch(',');
  if (rec.refusals == 0) {
    b.text("none");
  } else {
    b.text(to_string(static_cast<OperatorCommand>(rec.refused_command)));
    b.ch(':');
    b.text(to_string(static_cast<CommandRefusal>(rec.refusal)));
  }
  b.ch(',');
  b.num(rec.safety_open);
  b.ch(',');
  b.num(rec.safety_unknown);
  b.ch(',');
  b.num(rec.safety_outputs);
  b.ch('\n');
  return b.finish(out.data());
}

LogWriter::LogWriter(LogRing& ring, LogWriterOptions opt) : ring_(ring), opt_(opt) {
  if (opt_.batch == 0) opt_.batch = 1;
}

LogWriter::~LogWriter() { stop(); }

std::string LogWriter::open(const std::string& path) {
  if (file_ != nullptr || stopped_) return path + ": the log writer was already opened (" + path_ + ")";
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    const int err = errno;
    return path + ": cannot open for writing: " + std::strerror(err);
  }
  if (opt_.buffer_bytes > 0) {
    file_buffer_ = std::make_unique<char[]>(opt_.buffer_bytes);
    std::setvbuf(f, file_buffer_.get(), _IOFBF, opt_.buffer_bytes);
  }
  const std::string header = log_csv_header() + '\n';
  if (std::fputs(header.c_str(), f) == EOF || std::fflush(f) != 0) {
    const int err = errno;
    std::fclose(f);
    return path + ": cannot write the header: " + std::strerror(err);
  }
  path_ = path;
  file_ = f;
  batch_.resize(opt_.batch);
  thread_ = std::thread([this] { run(); });
  return {};
}

void LogWriter::note_error(const char* what, int err) {
  if (error_.empty()) error_ = path_ + ": " + what + ": " + std::strerror(err);
}

void LogWriter::write_row(const LogRecord& rec) {
  char line[kLogRowMaxChars];
  const std::size_t n = format_log_row(rec, line);
  // After the first error the rest is discarded; error_ says so in the summary.
  if (!error_.empty()) return;
  if (std::fwrite(line, 1, n, file_) != n) {
    note_error("write failed", errno);
    return;
  }
  unflushed_ = true;
  written_.store(written_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
}

void LogWriter::run() {
  // Threads inherit the creator's policy; if the main thread is already
  // SCHED_FIFO the writer must not compete with the loop.
  sched_param sp{};
  sp.sched_priority = 0;
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
  pthread_setname_np(pthread_self(), "stewart-log");

  using Clock = std::chrono::steady_clock;
  const auto flush_period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(opt_.flush_period));
  const auto idle = std::chrono::duration<double>(opt_.idle_sleep);
  auto next_flush = Clock::now() + flush_period;
  for (;;) {
    // Read the flag before popping: an empty pop after seeing it means every
    // record pushed before stop() was taken.
    const bool stopping = stop_.load(std::memory_order_acquire);
    const std::size_t n = ring_.pop_batch(batch_);
    for (std::size_t i = 0; i < n; ++i) write_row(batch_[i]);
    const auto now = Clock::now();
    if (unflushed_ && now >= next_flush) {
      if (std::fflush(file_) != 0) note_error("write failed", errno);
      unflushed_ = false;
      next_flush = now + flush_period;
    }
    if (n == 0) {
      if (stopping) break;
      std::this_thread::sleep_for(idle);
    }
  }
}

LogSummary LogWriter::stop() {
  // Before a successful open() there is nothing to stop (and open() may
  // still be retried).
  if (stopped_ || !thread_.joinable()) return summary_;
  stopped_ = true;
  stop_.store(true, std::memory_order_release);
  thread_.join();
  summary_.records = written_.load(std::memory_order_relaxed);
  summary_.dropped = ring_.dropped();
  if (error_.empty()) {
    if (std::fprintf(file_, "# records=%llu dropped=%llu\n", static_cast<unsigned long long>(summary_.records),
                     static_cast<unsigned long long>(summary_.dropped)) < 0)
      note_error("write failed", errno);
  }
  if (std::fclose(file_) != 0) note_error("close failed", errno);
  file_ = nullptr;
  summary_.error = error_;
  return summary_;
}

}  // namespace stewart::runtime
