// The output-string frames of hobby hosts (stewart/host/output_string.hpp):
// the format's syntax and its errors, binary and decimal frames byte by
// byte, resynchronising after garbage and cut frames.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "stewart/host/output_string.hpp"

namespace stewart::host {
namespace {

using Enc = OutputFormat::Encoding;
const char* kSimTools = "<255><255><Axis1a><Axis2a><Axis3a><Axis4a><Axis5a><Axis6a><10><13>";

OutputFormat format(const char* text, Enc e, int bits) {
  OutputFormat f;
  std::string why;
  EXPECT_TRUE(parse_output_format(text, e, bits, f, why)) << why;
  return f;
}

std::string error(const char* text, Enc e = Enc::kBinary, int bits = 16) {
  OutputFormat f;
  std::string why;
  EXPECT_FALSE(parse_output_format(text, e, bits, f, why)) << text;
  return why;
}

TEST(OutputString, TheFormatsSyntaxAndItsErrors) {
  const OutputFormat f = format(kSimTools, Enc::kBinary, 16);
  EXPECT_EQ(f.tokens, 10u);
  EXPECT_EQ(f.axes, 0x3F);
  EXPECT_EQ(f.token[0].byte, 255);
  EXPECT_TRUE(f.token[2].axis);
  EXPECT_EQ(f.token[7].index, 5);
  EXPECT_EQ(f.token[9].byte, 13);
  EXPECT_NE(error("<256><Axis1a>").find("<0> .. <255>"), std::string::npos);
  EXPECT_NE(error("<255><Axis7a>").find("accepted <0> .. <255> (a byte) and <Axis1a> .. <Axis6a>"), std::string::npos);
  EXPECT_NE(error("<255><Axis1a><Axis1a>").find("appears twice"), std::string::npos);
  EXPECT_NE(error("<255><10>").find("no <AxisKa>"), std::string::npos);
  EXPECT_NE(error("<Axis1a><Axis2a>").find("no literal byte"), std::string::npos);
  EXPECT_NE(error("<255><Axis1a", Enc::kBinary).find("without its '>'"), std::string::npos);
  EXPECT_NE(error("A<Axis1a><Axis2a>\n", Enc::kDecimal).find("followed by a separator"), std::string::npos);
  EXPECT_NE(error(kSimTools, Enc::kBinary, 12).find("accepted 8, 16 or 24"), std::string::npos);
}

TEST(OutputString, BinaryFramesByteByByteAndResynchronising) {
  OutputStringParser p(format(kSimTools, Enc::kBinary, 16));
  auto frame = [](std::array<std::uint16_t, 6> v) {
    std::vector<std::uint8_t> b = {255, 255};
    for (auto x : v) {
      b.push_back(static_cast<std::uint8_t>(x >> 8));
      b.push_back(static_cast<std::uint8_t>(x));
    }
    b.push_back(10);
    b.push_back(13);
    return b;
  };
  std::vector<std::uint8_t> stream = {1, 2, 3};  // garbage before the first header
  const auto a = frame({0, 65535, 32768, 255, 0xFF0A, 12345});
  stream.insert(stream.end(), a.begin(), a.end());
  const auto cut = frame({1, 2, 3, 4, 5, 6});
  stream.insert(stream.end(), cut.begin(), cut.begin() + 7);  // a frame cut short...
  const auto b = frame({7, 8, 9, 10, 11, 12});
  stream.insert(stream.end(), b.begin(), b.end());  // ...then whole ones: the first may be eaten
  const auto c = frame({13, 14, 15, 16, 17, 18});    // by the broken one (binary frames are positional)
  stream.insert(stream.end(), c.begin(), c.end());
  std::vector<std::array<std::uint32_t, 6>> got;
  std::array<std::uint32_t, 6> raw{};
  for (std::uint8_t x : stream)
    if (p.feed(x, raw)) got.push_back(raw);
  ASSERT_GE(got.size(), 1u);
  EXPECT_EQ(got[0], (std::array<std::uint32_t, 6>{0, 65535, 32768, 255, 0xFF0A, 12345}));
  // The cut frame runs into the next one: it breaks where the terminator
  // does not fit, and the stream finds its way back to whole frames.
  EXPECT_EQ(got.back(), (std::array<std::uint32_t, 6>{13, 14, 15, 16, 17, 18}));
  EXPECT_EQ(p.frames(), got.size());
  EXPECT_GE(p.dropped(), 1u);
}

TEST(OutputString, DecimalFramesEndEachAxisAtItsSeparator) {
  OutputStringParser p(format("A<Axis1a>,<Axis3a>,<Axis2a>\n", Enc::kDecimal, 8));
  std::array<std::uint32_t, 6> raw{};
  int frames = 0;
  for (char c : std::string("A128,0,255\nA1,2,3\nA300,1,1\nA9,9,9\n"))
    if (p.feed(static_cast<std::uint8_t>(c), raw)) {
      ++frames;
      if (frames == 1) {
        EXPECT_EQ(raw, (std::array<std::uint32_t, 6>{128, 255, 0, 0, 0, 0}));
      }
    }
  EXPECT_EQ(frames, 3) << "300 is beyond 8 bits: that frame is dropped";
  EXPECT_EQ(raw, (std::array<std::uint32_t, 6>{9, 9, 9, 0, 0, 0}));
  EXPECT_EQ(p.dropped(), 1u);
}

}  // namespace
}  // namespace stewart::host
