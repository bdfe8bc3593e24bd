// CiA 306 electronic data sheets: an EDS (what a drive's object dictionary
// holds: each object's data type, access and whether it maps into a PDO) or a
// DCF (an EDS plus the ParameterValue to configure at boot, as a CiA 302
// configuration manager writes them). EDS and DCF are INI files; libinih
// parses them, the line of each entry is tracked here (inih's Debian build
// does not pass it), and every problem is reported as `file:line: message`.
//
// Start-up code only.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace stewart::canopen {

// CiA 301 data types this reader knows (0x0001..0x001B).
namespace dtype {
inline constexpr std::uint16_t kBoolean = 0x0001, kInt8 = 0x0002, kInt16 = 0x0003, kInt32 = 0x0004, kUint8 = 0x0005,
                               kUint16 = 0x0006, kUint32 = 0x0007, kReal32 = 0x0008, kVisibleString = 0x0009,
                               kOctetString = 0x000A, kDomain = 0x000F, kInt64 = 0x0015, kUint64 = 0x001B;
}
// "UNSIGNED16", or "0x0017" for one this reader does not name.
std::string data_type_name(std::uint16_t t);

// One object or sub-index: [XXXX] (a VAR, sub 0), [XXXXsubN].
struct EdsEntry {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  int line = 0;                 // the section header's line
  std::string name;             // ParameterName
  std::uint8_t object_type = 7; // 7 VAR, 8 ARRAY, 9 RECORD (0x7 when not given)
  std::uint16_t data_type = 0;  // 0: not given (an ARRAY or RECORD header)
  std::string access;           // lower case: ro, wo, rw, rwr, rww, const ("" not given)
  bool pdo_mapping = false;
  std::optional<std::string> default_value;
  std::optional<std::string> parameter_value;  // a DCF's value to write at boot
  int parameter_value_line = 0;

  bool readable() const noexcept { return access == "ro" || access == "rw" || access == "rwr" || access == "rww" || access == "const"; }
  bool writable() const noexcept { return access == "wo" || access == "rw" || access == "rwr" || access == "rww"; }
};

struct EdsFile {
  std::string path;
  std::vector<EdsEntry> entries;  // file order
  const EdsEntry* find(std::uint16_t index, std::uint8_t sub) const noexcept;
};

struct EdsLoad {
  std::optional<EdsFile> file;      // set only when errors is empty
  std::vector<std::string> errors;  // `file:line: message`
  bool ok() const noexcept { return file.has_value(); }
};

EdsLoad load_eds(const std::string& path);
EdsLoad parse_eds(std::string_view text, std::string source_name);

// A value as the bytes an SDO download carries (little-endian), for a data
// type of this reader: integers (decimal, 0x hex, or $NODEID+N / N+$NODEID
// with the node id added), REAL32 (a decimal number), VISIBLE_STRING (the
// text). nullopt with `why` for anything else.
std::optional<std::vector<std::uint8_t>> encode_value(std::uint16_t data_type, std::string_view text, std::uint8_t node,
                                                      std::string& why);

// One SDO download the master makes at boot, before it maps the PDOs: a
// DCF's ParameterValue or a [can.drive.sdo] key. `text` is resolved for each
// drive (its node id) by encode_value().
struct BootWrite {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint16_t data_type = 0;
  std::string text;
  std::string origin;  // "drive.dcf:41" or "[can.drive.sdo] \"0x2001:0\"", for messages
};

// The DCF's ParameterValue entries as boot writes, in file order. The PDO
// communication and mapping objects (0x1400-0x1BFF) are left out (the master
// maps its PDOs itself) and counted in `pdo_skipped`. An entry whose value
// does not fit its data type, or that is not writable, is an error.
std::vector<BootWrite> boot_writes(const EdsFile& f, int& pdo_skipped, std::vector<std::string>& errors);

// What the master needs of a CiA 402 drive in cyclic synchronous torque
// mode, checked against its EDS/DCF: every object present, readable or
// writable as the master uses it, and the PDO-mapped ones mappable. One
// message per problem, naming the object, what the master does with it and
// (for an object that is present) its line. `heartbeat_consumer`: the drive
// must have 0x1016 (drive_watches_master = "heartbeat"); `node_guarding`:
// 0x100C and 0x100D ("node-guarding").
std::vector<std::string> check_for_master(const EdsFile& f, bool heartbeat_consumer, bool node_guarding = false);

}  // namespace stewart::canopen
