// HMAC-SHA256 with OpenSSL 3 (see hmac.hpp).
#include "stewart/host/hmac.hpp"

#include <openssl/core_names.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/params.h>

#include <cstring>

namespace stewart::host {

struct HmacSha256::Impl {
  EVP_MAC* mac = nullptr;
  EVP_MAC_CTX* ctx = nullptr;
};

namespace {
std::string openssl_error(const char* what) {
  char buf[256];
  const unsigned long e = ERR_get_error();
  if (e == 0) return std::string(what) + " failed";
  ERR_error_string_n(e, buf, sizeof buf);
  return std::string(what) + ": " + buf;
}
}  // namespace

HmacSha256::HmacSha256(std::span<const std::uint8_t> key) : impl_(new Impl) {
  impl_->mac = EVP_MAC_fetch(nullptr, "HMAC", nullptr);
  if (impl_->mac == nullptr) {
    error_ = openssl_error("EVP_MAC_fetch(HMAC)");
    return;
  }
  impl_->ctx = EVP_MAC_CTX_new(impl_->mac);
  if (impl_->ctx == nullptr) {
    error_ = openssl_error("EVP_MAC_CTX_new");
    return;
  }
  char digest[] = "SHA256";
  const OSSL_PARAM params[] = {OSSL_PARAM_construct_utf8_string(OSSL_MAC_PARAM_DIGEST, digest, 0), OSSL_PARAM_construct_end()};
  if (EVP_MAC_init(impl_->ctx, key.data(), key.size(), params) != 1) error_ = openssl_error("EVP_MAC_init");
}

HmacSha256::~HmacSha256() {
  if (impl_ != nullptr) {
    EVP_MAC_CTX_free(impl_->ctx);
    EVP_MAC_free(impl_->mac);
    delete impl_;
  }
}

bool HmacSha256::compute(std::span<const std::uint8_t> data, std::span<std::uint8_t, kTagBytes> out) noexcept {
  std::size_t len = 0;
  // init with no key restarts the MAC with the key already set.
  const bool ok = error_.empty() && EVP_MAC_init(impl_->ctx, nullptr, 0, nullptr) == 1 &&
                  EVP_MAC_update(impl_->ctx, data.data(), data.size()) == 1 &&
                  EVP_MAC_final(impl_->ctx, out.data(), &len, out.size()) == 1 && len == kTagBytes;
  if (!ok) std::memset(out.data(), 0, out.size());
  return ok;
}

}  // namespace stewart::host
