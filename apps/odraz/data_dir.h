// apps/odraz/data_dir.h: where the odraz executable finds its data (the
// default scenes, the plot scripts, the docs): share/odraz beside its own
// bin/ folder, found from the executable's path at run time, never from a
// path compiled in, so an installed prefix can be moved.
//
//   installed:   PREFIX/bin/odraz          -> PREFIX/share/odraz
//   build tree:  BUILD/apps/odraz/odraz    -> BUILD/apps/share/odraz (links into the source tree)
//
// ODRAZ_DATA_DIR, when set, names the folder instead.
#pragma once

#include <filesystem>
#include <string>

namespace odraz::cli {

// The data folder; throws RuntimeError naming where it looked when it is
// missing.
std::filesystem::path data_dir();

// data_dir() / relative, which must exist (RuntimeError otherwise, naming it).
std::string data_file(const std::string& relative);

}  // namespace odraz::cli
