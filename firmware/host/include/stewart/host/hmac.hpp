// HMAC-SHA256 (RFC 2104, FIPS 180-4) through OpenSSL 3's EVP_MAC, keyed once:
// each compute() re-initialises the keyed context, so the per-packet cost is
// the hash alone. The key is copied into OpenSSL's context only (memory,
// never logged or written). One instance per thread (a context is not
// shared): the receiver and the telemetry sender each hold their own.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "stewart/host/packet.hpp"

namespace stewart::host {

class HmacSha256 final : public Mac {
 public:
  explicit HmacSha256(std::span<const std::uint8_t> key);
  ~HmacSha256() override;
  HmacSha256(const HmacSha256&) = delete;
  HmacSha256& operator=(const HmacSha256&) = delete;

  // Empty when the context was built; else OpenSSL's reason.
  const std::string& error() const noexcept { return error_; }
  bool compute(std::span<const std::uint8_t> data, std::span<std::uint8_t, kTagBytes> out) noexcept override;

 private:
  struct Impl;
  Impl* impl_ = nullptr;
  std::string error_;
};

}  // namespace stewart::host
