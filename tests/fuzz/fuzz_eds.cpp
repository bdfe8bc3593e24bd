// libFuzzer target: the CiA 306 EDS/DCF reader (drivers/canopen eds.hpp),
// fed any text as a drive profile: parse_eds(), then on what it accepts the
// master's check, the boot writes and their encoding for the lowest and the
// highest node id. Beyond "no crash, no sanitizer report": every error names
// the file and a line inside the input, and an encoded value has the size of
// its data type (strings: the text's length).
//
// Input format: the bytes are the file's text. The seeds
// (tests/fuzz/corpus/eds/) are a short valid profile, a profile with errors,
// and the shipped firmware/config/drives/stewart-drive-sim.dcf.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "stewart/canopen/eds.hpp"

using namespace stewart::canopen;

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

int lines_in(std::string_view text) {
  int n = 1;
  for (const char c : text) n += c == '\n' ? 1 : 0;
  return n;
}

std::size_t size_of(std::uint16_t t) {
  switch (t) {
    case dtype::kBoolean:
    case dtype::kInt8:
    case dtype::kUint8: return 1;
    case dtype::kInt16:
    case dtype::kUint16: return 2;
    case dtype::kInt32:
    case dtype::kUint32:
    case dtype::kReal32: return 4;
    case dtype::kInt64:
    case dtype::kUint64: return 8;
    default: return 0;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const EdsLoad r = parse_eds(text, "in.dcf");
  const int lines = lines_in(text);
  for (const std::string& e : r.errors) {
    check(e.rfind("in.dcf:", 0) == 0);
    const int at = std::atoi(e.c_str() + 7);
    check(at >= 1 && at <= lines);
  }
  if (!r.ok()) return 0;
  (void)check_for_master(*r.file, true);
  int pdo = 0;
  std::vector<std::string> errors;
  for (const BootWrite& w : boot_writes(*r.file, pdo, errors)) {
    for (const std::uint8_t node : {std::uint8_t{1}, std::uint8_t{127}}) {
      std::string why;
      const auto bytes = encode_value(w.data_type, w.text, node, why);
      if (!bytes) continue;  // $NODEID+N may overflow for one node and not another
      if (w.data_type == dtype::kVisibleString) check(bytes->size() <= w.text.size());
      else check(bytes->size() == size_of(w.data_type));
    }
  }
  for (const std::string& e : errors) check(e.rfind("in.dcf:", 0) == 0);
  return 0;
}
