// [washout]: the classical washout's parameters (stewart/cueing/washout.hpp),
// declared once as a key list (stewart/config/section.hpp): reading with
// `file:line: key: message` errors, describe() and the documentation check.
// Start-up code.
#pragma once

#include <string>
#include <vector>

#include "stewart/config/reader.hpp"
#include "stewart/config/section.hpp"
#include "stewart/cueing/washout.hpp"

namespace stewart::cueing {

// Every key optional, WashoutConfig{}'s default; errors go to the table's document.
void read_washout_config(const config::Table& washout, WashoutConfig& into);
// [washout] as TOML that read_washout_config reads back to the same values.
std::string describe_washout_config(const WashoutConfig& c);
std::vector<config::KeyDoc> documented_washout_keys();

}  // namespace stewart::cueing
