// HMAC-SHA256 against RFC 4231's test vectors (cases 1, 2 and 6: a key
// longer than the block size), and the keyed context's reuse.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "stewart/host/hmac.hpp"

namespace stewart::host {
namespace {

std::string hex(std::span<const std::uint8_t> b) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (std::uint8_t x : b) {
    s += d[x >> 4];
    s += d[x & 15];
  }
  return s;
}

std::string tag_of(const std::vector<std::uint8_t>& key, const std::string& data) {
  HmacSha256 mac(key);
  EXPECT_EQ(mac.error(), "");
  std::array<std::uint8_t, kTagBytes> out{};
  const std::span<const std::uint8_t> in(reinterpret_cast<const std::uint8_t*>(data.data()), data.size());
  EXPECT_TRUE(mac.compute(in, out));
  // The same context again gives the same tag (re-initialised, key kept).
  std::array<std::uint8_t, kTagBytes> again{};
  EXPECT_TRUE(mac.compute(in, again));
  EXPECT_EQ(out, again);
  return hex(out);
}

TEST(HmacSha256, Rfc4231Case1) {
  EXPECT_EQ(tag_of(std::vector<std::uint8_t>(20, 0x0b), "Hi There"),
            "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
}

TEST(HmacSha256, Rfc4231Case2) {
  EXPECT_EQ(tag_of({'J', 'e', 'f', 'e'}, "what do ya want for nothing?"),
            "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
}

TEST(HmacSha256, Rfc4231Case6KeyLongerThanTheBlock) {
  EXPECT_EQ(tag_of(std::vector<std::uint8_t>(131, 0xaa), "Test Using Larger Than Block-Size Key - Hash Key First"),
            "60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54");
}

}  // namespace
}  // namespace stewart::host
