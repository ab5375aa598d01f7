#include "data_dir.h"

#include <cstdlib>
#include <system_error>

#include "common/error.h"

namespace odraz::cli {
namespace fs = std::filesystem;

namespace {

fs::path executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw RuntimeError("cannot find the odraz executable's own path (/proc/self/exe: " + ec.message() + ")");
  return exe.parent_path();
}

}  // namespace

fs::path data_dir() {
  if (const char* env = std::getenv("ODRAZ_DATA_DIR"); env && *env) {
    const fs::path dir(env);
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
      throw RuntimeError(std::string(env) + ": ODRAZ_DATA_DIR does not name a folder");
    return dir;
  }
  const fs::path dir = executable_dir().parent_path() / "share" / "odraz";
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw RuntimeError(dir.string() + ": odraz's data folder (scenes, plot scripts) is missing; reinstall, "
                       "or set ODRAZ_DATA_DIR");
  return dir;
}

std::string data_file(const std::string& relative) {
  const fs::path p = data_dir() / relative;
  std::error_code ec;
  if (!fs::exists(p, ec)) throw RuntimeError(p.string() + ": missing from odraz's data folder; reinstall");
  return p.string();
}

}  // namespace odraz::cli
