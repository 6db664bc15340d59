#include "studies/install/install_paths.hpp"

#include <dlfcn.h>

#include <filesystem>
#include <system_error>

namespace lotus::studies {

namespace {
namespace fs = std::filesystem;

/// The first ancestor of `file`'s folder (at most 6 levels up) holding share/lotus/data.
std::optional<std::string> share_above(const fs::path& file) {
  std::error_code ec;
  fs::path dir = fs::weakly_canonical(file, ec).parent_path();
  for (int up = 0; up < 6 && !dir.empty(); ++up) {
    if (fs::is_directory(dir / "share" / "lotus" / "data", ec)) return (dir / "share" / "lotus").string();
    if (dir == dir.parent_path()) break;
    dir = dir.parent_path();
  }
  return std::nullopt;
}
}  // namespace

std::optional<std::string> installed_share_dir() {
  // the shared object holding this function (the Python module), else the executable
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&installed_share_dir), &info) != 0 && info.dli_fname && *info.dli_fname)
    if (auto s = share_above(info.dli_fname)) return s;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec)
    if (auto s = share_above(exe)) return s;
  return std::nullopt;
}

}  // namespace lotus::studies
