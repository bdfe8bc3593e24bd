// The user-space bus (udp:PATH): CAN for kernels without CAN, and for tests.
//
// PATH is a directory; each transport binds two non-blocking Unix datagram
// sockets: PATH/<pid>-<n>.sock for frames and PATH/<pid>-<n>.hello for
// introductions. On open it sends, from its frame socket, a hello to the
// .hello socket of every peer whose .sock it finds; the peer learns the
// newcomer's frame address from recvfrom. send() first reads its own .hello
// socket (one syscall, EAGAIN when nobody new came), then passes the frame
// to every known peer, so every transport on PATH sees every frame the
// others send, never its own, in each sender's order — also a transport that
// only sends, and frames sent right after another transport opened.
// Introductions have their own socket so that learning a peer never means
// reading (or holding back) frames, and fd() stays the one socket that
// frames arrive on.
// A Unix datagram socket rather than UDP: the directory's mode keeps other
// users off the bus (a stray datagram could move the platform), a full
// receiver gives the sender EAGAIN instead of a silent drop, and a gone peer
// gives ECONNREFUSED/ENOENT, so dead peers and stale files are cleaned up.
//
// What a member sees is what a node on a real wire sees: every frame once,
// in each sender's order, whatever the other members do. A receiver's queue
// holds only net.unix.max_dgram_qlen + 1 datagrams (11 by default, from all
// senders together), so each sender keeps its last bus::kSenderBacklog
// frames, and a peer whose queue is full gets the ones it has not had, in
// order, when the sender next sends, receives, waits or closes: never again
// to the peers that did take them, and never refused to the caller (send()
// is kSent; it used to be kBusy when one peer's queue was full and the
// others had the frame, so every caller's retry repeated it to them: a
// stopped stewart-can dump made the drive simulator repeat SDO segments to
// stewartd). A peer more than the backlog behind loses its oldest frames
// (counted in peer_lost): the overrun of a real node that does not read its
// receive FIFO, which costs nobody else anything.
#include <dirent.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "stewart/can/bus_record.hpp"
#include "transports.hpp"

namespace stewart::can::detail {
namespace {

constexpr std::size_t kMaxPeers = 32;
std::atomic<unsigned> g_next_socket{0};  // <n> of <pid>-<n>.sock, per process

constexpr std::size_t kBacklog = bus::kSenderBacklog;
// While peers are behind, wait() looks for room in their queues this often
// (a full queue of another socket is nothing poll() can wait for).
constexpr std::int64_t kRetryEvery = 1'000'000;  // [ns]
// A closing transport goes on passing its backlog to peers that read it
// until one makes no progress for this long (a stopped process).
constexpr std::int64_t kLinger = 500'000'000;  // [ns]

std::int64_t now_ns() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

constexpr char kFrameSuffix[] = ".sock";
constexpr char kHelloSuffix[] = ".hello";

bool ends_with(const char* s, const char* suffix) {
  const std::size_t n = std::strlen(s), m = std::strlen(suffix);
  return n >= m && std::strcmp(s + n - m, suffix) == 0;
}

// Fills addr with path; false when the path does not fit in sun_path.
bool make_addr(const std::string& path, sockaddr_un& addr, socklen_t& len) {
  if (path.size() >= sizeof addr.sun_path) return false;
  addr = sockaddr_un{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + path.size() + 1);
  return true;
}

// PATH/x.sock → PATH/x.hello, without allocating; false if it does not fit.
bool hello_addr_of(const sockaddr_un& frame_addr, sockaddr_un& out, socklen_t& len) noexcept {
  const std::size_t n = ::strnlen(frame_addr.sun_path, sizeof frame_addr.sun_path);
  const std::size_t base = n - (sizeof kFrameSuffix - 1);
  if (n < sizeof kFrameSuffix - 1 || base + sizeof kHelloSuffix > sizeof out.sun_path) return false;
  out.sun_family = AF_UNIX;
  std::memcpy(out.sun_path, frame_addr.sun_path, base);
  std::memcpy(out.sun_path + base, kHelloSuffix, sizeof kHelloSuffix);
  len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + base + sizeof kHelloSuffix);
  return true;
}

// Both files of a peer that is gone (its process died without closing).
void unlink_peer_files(const sockaddr_un& frame_addr) noexcept {
  sockaddr_un h;
  socklen_t len;
  ::unlink(frame_addr.sun_path);
  if (hello_addr_of(frame_addr, h, len)) ::unlink(h.sun_path);
}

// Sends a hello from fd to the .hello socket of the peer at frame_addr:
// 0 when delivered, else the errno.
int say_hello(int fd, const sockaddr_un& frame_addr) noexcept {
  sockaddr_un h;
  socklen_t len;
  if (!hello_addr_of(frame_addr, h, len)) return ENAMETOOLONG;
  const bus::Record hello = bus::encode_hello();
  for (;;) {
    const ssize_t n = ::sendto(fd, hello.data(), hello.size(), MSG_DONTWAIT | MSG_NOSIGNAL,
                               reinterpret_cast<const sockaddr*>(&h), len);
    if (n == static_cast<ssize_t>(hello.size())) return 0;
    if (n >= 0) return EIO;
    if (errno != EINTR) return errno;
  }
}

class UserSpaceBus final : public Transport {
 public:
  UserSpaceBus(std::string name, int fd, int hello_fd, std::string own_path, std::string own_hello_path,
               std::span<const Filter> filters, bool error_frames)
      : name_(std::move(name)),
        own_path_(std::move(own_path)),
        own_hello_path_(std::move(own_hello_path)),
        filters_(filters.begin(), filters.end()),
        fd_(fd),
        hello_fd_(hello_fd),
        error_frames_(error_frames) {
    dir_prefix_ = own_path_.substr(0, own_path_.rfind('/') + 1);
  }
  ~UserSpaceBus() override {
    linger();
    // The frame socket first: a newcomer that still finds .sock finds .hello.
    ::unlink(own_path_.c_str());
    ::unlink(own_hello_path_.c_str());
    ::close(fd_);
    ::close(hello_fd_);
  }
  UserSpaceBus(const UserSpaceBus&) = delete;
  UserSpaceBus& operator=(const UserSpaceBus&) = delete;

  const std::string& name() const noexcept override { return name_; }
  int fd() const noexcept override { return fd_; }
  const TransportCounters& counters() const noexcept override { return counters_; }

  // Open-time: a hello to every peer found in dir; the files of dead peers
  // are removed.
  void scan(const std::string& dir, const std::string& own_file) {
    DIR* d = ::opendir(dir.c_str());
    if (d == nullptr) return;
    while (const dirent* e = ::readdir(d)) {
      if (!ends_with(e->d_name, kFrameSuffix) || own_file == e->d_name) continue;
      sockaddr_un addr;
      socklen_t len;
      if (!make_addr(dir + "/" + e->d_name, addr, len)) continue;
      const int err = say_hello(fd_, addr);
      if (err == 0)
        add_peer(addr, len, false);
      else if (err == EAGAIN || err == EWOULDBLOCK || err == ENOBUFS)
        add_peer(addr, len, true);  // its hello queue is full: again later
      else if (err == ECONNREFUSED || err == ENOENT)
        unlink_peer_files(addr);  // left by a process that died
      // EACCES, ENOTSOCK, EPROTOTYPE, ENAMETOOLONG: not a peer of ours.
    }
    ::closedir(d);
  }

  SendStatus send(const Frame& f) noexcept override {
    if (!bus::valid(f)) return fail(EINVAL);
    read_hellos();  // a newcomer starts with this frame
    // A peer the whole backlog behind loses its oldest frame to this one.
    for (std::size_t i = 0; i < npeers_; ++i)
      if (head_ - peers_[i].next == kBacklog) {
        ++peers_[i].next;
        ++counters_.peer_lost;
      }
    ring_[head_ % kBacklog] = bus::encode(f);
    ++head_;
    if (const int hard = pass_on(); hard != 0) return fail(hard);
    ++counters_.sent;
    return SendStatus::kSent;
  }

  bool receive(Frame& out) noexcept override {
    for (;;) {
      std::uint8_t buf[bus::kRecordSize + 1];  // one byte more: a longer datagram is malformed, not cut
      sockaddr_un from;
      socklen_t from_len = sizeof from;
      const ssize_t n = ::recvfrom(fd_, buf, sizeof buf, MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &from_len);
      if (n < 0) {
        const int e = errno;
        if (e == EINTR) continue;
        if (e != EAGAIN && e != EWOULDBLOCK) counters_.last_errno = e;
        read_hellos();
        if (hellos_pending_ > 0) retry_hellos();
        if (behind_ > 0) (void)pass_on();
        return false;
      }
      Frame f;
      const bus::Decoded d = bus::decode(buf, static_cast<std::size_t>(n), f);
      if (d == bus::Decoded::kMalformed) {
        ++counters_.malformed;
        continue;
      }
      note_sender(from, from_len);
      if (d == bus::Decoded::kHello) continue;
      if (f.is_error()) {
        if (!error_frames_ || (f.id & kErrorClasses) == 0) {
          ++counters_.filtered;
          continue;
        }
        ++counters_.error_frames;
        out = f;
        return true;
      }
      if (!passes(f)) {
        ++counters_.filtered;
        continue;
      }
      ++counters_.received;
      out = f;
      return true;
    }
  }

  bool wait(std::int64_t timeout_ns) noexcept override {
    read_hellos();
    if (hellos_pending_ > 0) retry_hellos();
    if (behind_ > 0) (void)pass_on();
    if (behind_ == 0) return wait_readable(fd_, timeout_ns);
    // Peers are behind: look for room in their queues every kRetryEvery.
    const std::int64_t deadline = timeout_ns < 0 ? -1 : now_ns() + timeout_ns;
    for (;;) {
      const std::int64_t left = deadline < 0 ? -1 : std::max<std::int64_t>(0, deadline - now_ns());
      const std::int64_t slice = behind_ == 0 ? left : (left < 0 ? kRetryEvery : std::min(left, kRetryEvery));
      if (wait_readable(fd_, slice)) return true;
      if (slice == left) return false;  // (the whole wait, or its end)
      (void)pass_on();
    }
  }

 private:
  struct Peer {
    sockaddr_un addr;
    socklen_t len;
    bool hello_pending;
    std::uint64_t next;     // the first frame (of head_'s count) it has not got
    std::uint64_t refused;  // 1 + the frame its full queue last refused (0: none)
  };

  // Passes every peer the frames it has not got, in order, until its queue
  // is full; peers that are gone are removed. 0, or the errno of a send that
  // failed otherwise (that copy is lost).
  int pass_on() noexcept {
    int hard = 0;
    behind_ = 0;
    for (std::size_t i = 0; i < npeers_;) {
      Peer& p = peers_[i];
      bool gone = false;
      while (p.next < head_) {
        const bus::Record& r = ring_[p.next % kBacklog];
        const ssize_t n = ::sendto(fd_, r.data(), r.size(), MSG_DONTWAIT | MSG_NOSIGNAL,
                                   reinterpret_cast<const sockaddr*>(&p.addr), p.len);
        if (n == static_cast<ssize_t>(r.size())) {
          ++p.next;
          if (p.hello_pending) {  // the frame told it our address
            p.hello_pending = false;
            --hellos_pending_;
          }
          continue;
        }
        const int e = n < 0 ? errno : EIO;
        if (e == EINTR) continue;
        if (e == EAGAIN || e == EWOULDBLOCK || e == ENOBUFS) {
          if (p.refused != p.next + 1) {
            p.refused = p.next + 1;
            ++counters_.peer_waited;
          }
          break;
        }
        if (e == ECONNREFUSED || e == ENOENT) {
          remove_peer(i, e == ECONNREFUSED);
          gone = true;
          break;
        }
        hard = e;
        counters_.last_errno = e;
        ++p.next;
        ++counters_.peer_lost;
        break;
      }
      if (gone) continue;
      if (p.next < head_) ++behind_;
      ++i;
    }
    return hard;
  }

  // Frames the peers have still to get.
  std::uint64_t owed() const noexcept {
    std::uint64_t n = 0;
    for (std::size_t i = 0; i < npeers_; ++i) n += head_ - peers_[i].next;
    return n;
  }

  // The backlog goes out (the last frames of a tool that sends and exits,
  // a stop before stewartd exits) while the peers behind make progress.
  void linger() noexcept {
    std::int64_t progress = now_ns();
    std::uint64_t left = owed();
    while (left > 0) {
      (void)pass_on();
      const std::uint64_t now_left = owed();
      const std::int64_t t = now_ns();
      if (now_left < left)
        progress = t;
      else if (t - progress > kLinger)
        break;
      left = now_left;
      if (left == 0) break;
      timespec ts{0, static_cast<long>(kRetryEvery)};
      ::nanosleep(&ts, nullptr);
    }
  }

  SendStatus fail(int e) noexcept {
    ++counters_.send_failed;
    counters_.last_errno = e;
    return SendStatus::kFailed;
  }

  bool passes(const Frame& f) const noexcept {
    if (filters_.empty()) return true;
    for (const Filter& flt : filters_)
      if ((f.id & flt.mask) == (flt.id & flt.mask)) return true;
    return false;
  }

  bool same(const Peer& p, const sockaddr_un& a, socklen_t len) const noexcept {
    return p.len == len && std::memcmp(p.addr.sun_path, a.sun_path, len - offsetof(sockaddr_un, sun_path)) == 0;
  }

  // A sender's address as this transport spells the bus: its file name in
  // our directory. The sender bound its socket with its own spelling of the
  // path (relative to its working directory, through a symlink); keyed by
  // that, one peer found by the scan and heard from would be two, and every
  // frame would reach it twice. False for an unnamed or abstract sender, or
  // a name that does not fit.
  bool local_address(const sockaddr_un& a, socklen_t len, sockaddr_un& out, socklen_t& out_len) const noexcept {
    if (len <= offsetof(sockaddr_un, sun_path) + 1 || a.sun_path[0] == '\0') return false;
    const std::size_t n = ::strnlen(a.sun_path, len - offsetof(sockaddr_un, sun_path));
    std::size_t base = 0;
    for (std::size_t i = 0; i < n; ++i)
      if (a.sun_path[i] == '/') base = i + 1;
    const std::size_t bn = n - base, dn = dir_prefix_.size();
    if (bn == 0 || dn + bn >= sizeof out.sun_path) return false;
    out.sun_family = AF_UNIX;
    std::memcpy(out.sun_path, dir_prefix_.data(), dn);
    std::memcpy(out.sun_path + dn, a.sun_path + base, bn);
    out.sun_path[dn + bn] = '\0';
    out_len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + dn + bn + 1);
    return true;
  }

  void note_sender(const sockaddr_un& from, socklen_t from_len) noexcept {
    sockaddr_un a;
    socklen_t len;
    if (!local_address(from, from_len, a, len)) return;
    if (last_sender_ < npeers_ && same(peers_[last_sender_], a, len)) return;
    for (std::size_t i = 0; i < npeers_; ++i)
      if (same(peers_[i], a, len)) {
        last_sender_ = i;
        return;
      }
    if (add_peer(a, len, false)) last_sender_ = npeers_ - 1;
  }

  bool add_peer(const sockaddr_un& a, socklen_t len, bool hello_pending) noexcept {
    for (std::size_t i = 0; i < npeers_; ++i)
      if (same(peers_[i], a, len)) return true;
    if (npeers_ == kMaxPeers) {
      ++counters_.peer_overflow;
      return false;
    }
    peers_[npeers_++] = Peer{a, len, hello_pending, head_, 0};  // from the next frame on
    if (hello_pending) ++hellos_pending_;
    counters_.peers = static_cast<std::uint32_t>(npeers_);
    return true;
  }

  // Order of the table does not matter (each peer keeps its own queue and
  // its place in the backlog), so the last entry fills the hole.
  void remove_peer(std::size_t i, bool stale_file) noexcept {
    if (stale_file) unlink_peer_files(peers_[i].addr);
    if (peers_[i].hello_pending) --hellos_pending_;
    peers_[i] = peers_[npeers_ - 1];
    --npeers_;
    counters_.peers = static_cast<std::uint32_t>(npeers_);
  }

  void retry_hellos() noexcept {
    for (std::size_t i = 0; i < npeers_;) {
      Peer& p = peers_[i];
      if (!p.hello_pending) {
        ++i;
        continue;
      }
      const int e = say_hello(fd_, p.addr);
      if (e == 0) {
        p.hello_pending = false;
        --hellos_pending_;
      } else if (e == ECONNREFUSED || e == ENOENT) {
        remove_peer(i, true);
        continue;
      }
      ++i;
    }
  }

  // Every hello waiting on our .hello socket: its sender becomes a peer.
  void read_hellos() noexcept {
    for (;;) {
      std::uint8_t buf[bus::kRecordSize + 1];
      sockaddr_un from;
      socklen_t from_len = sizeof from;
      const ssize_t n = ::recvfrom(hello_fd_, buf, sizeof buf, MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&from), &from_len);
      if (n < 0) {
        if (errno == EINTR) continue;
        return;
      }
      Frame unused;
      if (bus::decode(buf, static_cast<std::size_t>(n), unused) != bus::Decoded::kHello) {
        ++counters_.malformed;
        continue;
      }
      note_sender(from, from_len);
    }
  }

  std::string name_, own_path_, own_hello_path_;
  std::string dir_prefix_;  // own_path_'s directory and '/': how this transport spells the bus
  std::vector<Filter> filters_;  // fixed after open
  int fd_, hello_fd_;
  bool error_frames_;
  std::array<Peer, kMaxPeers> peers_{};
  std::size_t npeers_ = 0, hellos_pending_ = 0, last_sender_ = 0;
  std::size_t behind_ = 0;  // peers that had not got every frame at the last pass_on()
  // The last kBacklog frames sent: frame k (counting from 0) is ring_[k % kBacklog].
  std::array<bus::Record, kBacklog> ring_{};
  std::uint64_t head_ = 0;  // frames sent
  TransportCounters counters_;
};

std::string errno_text(int e) { return std::strerror(e); }

}  // namespace

OpenResult open_user_space_bus(const std::string& name, const std::string& dir_in, std::span<const Filter> filters,
                               bool error_frames) {
  std::string dir = dir_in;
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  auto fail = [&](const std::string& why) { return OpenResult{nullptr, "user-space bus '" + name + "': " + why}; };

  if (::mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST) {
    if (errno != ENOENT) return fail("cannot create the directory '" + dir + "': " + errno_text(errno));
    std::error_code ec;
    std::filesystem::create_directories(std::filesystem::path(dir).parent_path(), ec);
    if (ec) return fail("cannot create the directory '" + dir + "': " + ec.message());
    if (::mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST)
      return fail("cannot create the directory '" + dir + "': " + errno_text(errno));
  }
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) return fail("cannot read '" + dir + "': " + errno_text(errno));
  if (!S_ISDIR(st.st_mode)) return fail("'" + dir + "' exists and is not a directory (the bus is a directory of sockets)");

  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  const int hello_fd = fd < 0 ? -1 : ::socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0 || hello_fd < 0) {
    const int e = errno;
    if (fd >= 0) ::close(fd);
    return fail("socket(AF_UNIX, SOCK_DGRAM) failed: " + errno_text(e));
  }
  auto give_up = [&](const std::string& why) {
    ::close(fd);
    ::close(hello_fd);
    return fail(why);
  };

  // <pid>-<n>: .hello is bound before .sock, so whoever finds .sock can say
  // hello. A name taken by a live socket (another pid namespace sharing the
  // directory, a stale file from a reused pid) moves on to n+1.
  std::string file, path, hello_path;
  for (int attempt = 0;; ++attempt) {
    const std::string stem = std::to_string(::getpid()) + "-" + std::to_string(g_next_socket.fetch_add(1));
    file = stem + kFrameSuffix;
    path = dir + "/" + file;
    hello_path = dir + "/" + stem + kHelloSuffix;
    sockaddr_un addr, hello_addr;
    socklen_t len, hello_len;
    if (!make_addr(path, addr, len) || !make_addr(hello_path, hello_addr, hello_len))
      return give_up("the socket path '" + hello_path + "' is " + std::to_string(hello_path.size()) +
                     " bytes, longer than the " + std::to_string(sizeof addr.sun_path - 1) +
                     " a Unix socket address holds; use a shorter PATH");
    if (::bind(hello_fd, reinterpret_cast<const sockaddr*>(&hello_addr), hello_len) != 0) {
      const int e = errno;
      if (e == EADDRINUSE && attempt < 100) continue;
      return give_up("cannot bind '" + hello_path + "': " + errno_text(e));
    }
    if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), len) == 0) break;
    const int e = errno;
    ::unlink(hello_path.c_str());
    if (e != EADDRINUSE || attempt == 100) return give_up("cannot bind '" + path + "': " + errno_text(e));
    // The .hello socket is bound now and cannot be bound again: start over
    // with fresh sockets (and the next n).
    ::close(fd);
    ::close(hello_fd);
    return open_user_space_bus(name, dir_in, filters, error_frames);
  }
  auto bus = std::make_unique<UserSpaceBus>(name, fd, hello_fd, path, hello_path, filters, error_frames);
  bus->scan(dir, file);
  return {std::move(bus), {}};
}

}  // namespace stewart::can::detail
