#include "studies/output/output_folder.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <set>

#include "core/errors/input_error.hpp"
#include "studies/output/sha256.hpp"

namespace lotus::studies {

namespace {
namespace fs = std::filesystem;

std::string reason(int err) { return std::strerror(err); }

/// A manifest entry is removed only when it is a plain relative path inside the folder (a
/// manifest edited to say "../x" or "/etc/x" removes nothing outside).
bool inside(const std::string& rel) {
  const fs::path p = fs::path(rel).lexically_normal();
  if (rel.empty() || p.is_absolute() || p.empty()) return false;
  for (const auto& part : p)
    if (part == ".." || part == ".") return false;
  return true;
}

/// The files a manifest lists: "outputs" (every command's manifest.json) or "files" (the older
/// manifest of `lotus run`), each an object with "file".
std::vector<std::string> manifest_files(const fs::path& manifest) {
  std::vector<std::string> names;
  std::ifstream f(manifest);
  if (!f) return names;
  const nlohmann::json j = nlohmann::json::parse(f, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return names;
  for (const char* key : {"outputs", "files"}) {
    const auto it = j.find(key);
    if (it == j.end() || !it->is_array()) continue;
    for (const auto& e : *it)
      if (e.is_object() && e.contains("file") && e["file"].is_string()) names.push_back(e["file"].get<std::string>());
  }
  return names;
}
}  // namespace

FolderMode folder_mode(bool overwrite, bool resume, const std::string& where) {
  if (overwrite && resume)
    throw InputError(where, "--overwrite/--resume", "both given",
                     "at most one: --overwrite replaces the previous run's files, --resume continues it");
  return overwrite ? FolderMode::overwrite : resume ? FolderMode::resume : FolderMode::fresh;
}

std::string manifest_name(const std::string& command) {
  return command == "ocp" ? "manifest_ocp.json" : "manifest.json";
}

OutputFolder::OutputFolder(const fs::path& dir, FolderMode mode, const std::string& command,
                           const std::vector<std::string>& always_written)
    : dir_(dir), mode_(mode) {
  const std::string d = dir.string();
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw OutputError("cannot use output folder " + d + ": creating it failed: " +
                      (ec ? ec.message() : std::string("a file of that name is in the way")) +
                      " (--out must name a folder that can be created and written)");
  const fs::path lock = dir / kLockFileName;
  lock_fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (lock_fd_ < 0)
    throw OutputError("cannot use output folder " + d + ": it is not writable (creating " + lock.string() +
                      " failed: " + reason(errno) + ")");
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    char pid[32] = {};
    const ssize_t n = ::pread(lock_fd_, pid, sizeof pid - 1, 0);
    std::string holder = n > 0 ? std::string(pid, std::size_t(n)) : std::string();
    while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
    ::close(lock_fd_);
    lock_fd_ = -1;
    if (e == EWOULDBLOCK)
      throw OutputError("output folder " + d + " is in use: another lotus run" +
                        (holder.empty() ? "" : " (pid " + holder + ")") + " holds its lock " + lock.string() +
                        "; wait for it to finish or choose another --out");
    throw OutputError("cannot lock output folder " + d + ": flock on " + lock.string() + " failed: " + reason(e));
  }
  // Writability up front: the pid goes into the lock file, written and fsync'ed (a full disk or
  // a read-only file system fails here, before any work).
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(lock_fd_, 0) != 0 || ::pwrite(lock_fd_, pid.data(), pid.size(), 0) != ssize_t(pid.size()) ||
      ::fsync(lock_fd_) != 0) {
    const int e = errno;
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw OutputError("cannot use output folder " + d + ": it is not writable (writing " + lock.string() +
                      " failed: " + reason(e) + ")");
  }

  try {
    apply_mode(command, always_written);
  } catch (...) {
    // A constructor that throws runs no destructor: release the lock here, or a long-lived
    // process (the Python module) would keep the folder locked.
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw;
  }
}

void OutputFolder::apply_mode(const std::string& command, const std::vector<std::string>& always_written) {
  const fs::path& dir = dir_;
  const std::string d = dir.string();
  const FolderMode mode = mode_;
  std::error_code ec;
  std::vector<std::string> present;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.path().filename() != kLockFileName) present.push_back(entry.path().filename().string());
  std::sort(present.begin(), present.end());
  if (present.empty() || mode == FolderMode::resume) return;
  if (mode == FolderMode::fresh) {
    std::string some;
    for (std::size_t k = 0; k < present.size() && k < 5; ++k) some += (k ? ", " : "") + present[k];
    if (present.size() > 5) some += ", ...";
    throw InputError("lotus " + command, "--out", d,
                     "a new or empty folder (it holds " + std::to_string(present.size()) +
                         (present.size() == 1 ? " entry: " : " entries: ") + some +
                         "); pass --overwrite to replace the previous run's files" +
                         (command == "sweep" || command == "batch" || command == "pareto" || command == "run"
                              ? " or --resume to continue it"
                              : "") +
                         ", or choose another --out");
  }
  // --overwrite: remove what the previous run of this command wrote.
  const std::string manifest = manifest_name(command);
  std::set<std::string> owned(always_written.begin(), always_written.end());
  for (const std::string& f : manifest_files(dir / manifest)) owned.insert(f);
  owned.insert(manifest);
  std::set<fs::path> parents;
  for (const std::string& rel : owned) {
    if (!inside(rel)) continue;
    const fs::path p = dir / fs::path(rel).lexically_normal();
    if (!fs::is_regular_file(fs::symlink_status(p, ec))) continue;
    if (!fs::remove(p, ec) || ec)
      throw OutputError("--overwrite: cannot remove " + p.string() + ": " + (ec ? ec.message() : "not removed"));
    removed_.push_back(rel);
    for (fs::path q = fs::path(rel).lexically_normal().parent_path(); !q.empty(); q = q.parent_path())
      parents.insert(q);
  }
  // Temporaries of interrupted atomic writes, in the folder and the folders it listed.
  parents.insert(fs::path());
  for (const fs::path& q : parents)
    for (const auto& entry : fs::directory_iterator(dir / q, ec))
      if (entry.is_regular_file() && is_atomic_temporary(entry.path().filename().string())) {
        fs::remove(entry.path(), ec);
        removed_.push_back((q / entry.path().filename()).string());
      }
  // Sub-folders the old files were in, when now empty (deepest first).
  std::vector<fs::path> sub(parents.begin(), parents.end());
  std::sort(sub.begin(), sub.end(), [](const fs::path& a, const fs::path& b) { return a.string() > b.string(); });
  for (const fs::path& q : sub)
    if (!q.empty() && fs::is_directory(dir / q, ec) && fs::is_empty(dir / q, ec)) fs::remove(dir / q, ec);
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.path().filename() != kLockFileName) kept_.push_back(entry.path().filename().string());
  std::sort(kept_.begin(), kept_.end());
}

void OutputFolder::write(const std::string& rel, std::string_view content, const std::string& description) {
  const fs::path p = dir_ / rel;
  if (p.has_parent_path() && p.parent_path() != dir_) {
    std::error_code ec;
    fs::create_directories(p.parent_path(), ec);
    if (ec)
      throw OutputError("cannot write " + p.string() + ": creating " + p.parent_path().string() +
                        " failed: " + ec.message());
  }
  write_file_atomic(p, content);
  std::erase_if(outputs_, [&](const Output& o) { return o.file == rel; });
  outputs_.push_back({rel, sha256_hex(content), content.size(), description});
}

bool OutputFolder::record(const std::string& rel, const std::string& description) {
  const fs::path p = dir_ / rel;
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return false;
  std::erase_if(outputs_, [&](const Output& o) { return o.file == rel; });
  outputs_.push_back({rel, sha256_file_hex(p.string()), fs::file_size(p, ec), description});
  return true;
}

void OutputFolder::describe(const std::string& rel, const std::string& description) {
  for (Output& o : outputs_)
    if (o.file == rel) o.description = description;
}

OutputFolder::~OutputFolder() {
  // The lock file stays (removing it would race with a run that opened it a moment ago); the lock
  // goes with the descriptor.
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

}  // namespace lotus::studies
