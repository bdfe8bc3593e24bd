// What the programs share about where they run: whether a program is on PATH
// (e.g. gnuplot, for the figures the tools draw when it is installed and
// skip, saying so, when it is not), and which configuration file they read
// when no --config is given.
#pragma once

#include <string>

namespace stewart {

bool on_path(const char* program);

// The configuration a program reads without --config. Run from the build
// tree (its executable in the build's bin/): the source tree's
// firmware/config/stewartd.toml, so a fresh checkout runs as README says.
// Installed (anywhere else): <prefix>/etc/stewart/<installed_name>, and
// /etc/stewart/<installed_name> for the prefix /usr (the packages' layout,
// install_files.cmake; DESTDIR/usr reads DESTDIR/etc), whether or not a
// source tree is on the machine.
std::string default_config_file(const char* installed_name = "stewartd.toml");

// The same rule for --help (and so the man pages, which help2man makes in
// the build tree): " [default: /etc/stewart/NAME; from a build tree: the
// source tree's firmware/config/stewartd.toml]".
std::string default_config_help(const char* installed_name = "stewartd.toml");

}  // namespace stewart
