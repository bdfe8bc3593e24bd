// [safety]'s reader, cross-check and writer (safety_config.cpp), for the
// loader and describe().
#pragma once

#include <string>

#include "stewart/config/reader.hpp"
#include "stewart/runtime/config.hpp"

namespace stewart::runtime {

void read_safety(const config::Table& root, RuntimeConfig& c);
// After [motion] and [limits]: a power input's park must fit the UPS's hold time.
void check_safety(const config::Table& root, const RuntimeConfig& c);
// The tables as TOML, loadable again (empty without [safety]).
std::string describe_safety(const SafetyConfig& s);
// One input in words, for --check-config and messages.
std::string describe_safety_line(const SafetyInput& i);

}  // namespace stewart::runtime
