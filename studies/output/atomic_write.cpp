#include "studies/output/atomic_write.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <utility>
#include <vector>

namespace lotus::studies {

namespace {
namespace fs = std::filesystem;
constexpr std::string_view kTmpTag = ".lotus-tmp-";

std::string os_reason(int err) { return std::strerror(err); }

/// The mode a plain open(2) would give a new file: 0666 less the process's umask (mkstemp makes
/// 0600). The umask is read once (umask(2) can only be read by setting it).
mode_t new_file_mode() {
  static const mode_t mode = [] {
    const mode_t old = ::umask(022);
    ::umask(old);
    return mode_t(0666 & ~old);
  }();
  return mode;
}

[[noreturn]] void fail(const fs::path& path, const std::string& step, int err, const std::string& tmp = "") {
  if (!tmp.empty()) ::unlink(tmp.c_str());
  throw OutputError("cannot write " + path.string() + ": " + step + " failed: " + os_reason(err) +
                    (tmp.empty() ? "" : " (the temporary " + tmp + " was removed; no file was replaced)"));
}
}  // namespace

bool is_atomic_temporary(const std::string& name) {
  return name.size() > kTmpTag.size() + 1 && name[0] == '.' && name.find(kTmpTag) != std::string::npos;
}

AtomicFile::AtomicFile(const fs::path& path) : path_(path) {
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::string tmp_name(1, '.');  // appended piecewise: GCC 12 warns (-Wrestrict, falsely) on "." + string
  tmp_name.append(path.filename().string()).append(kTmpTag).append("XXXXXX");
  std::string templ = (dir / tmp_name).string();
  std::vector<char> buf(templ.begin(), templ.end());
  buf.push_back('\0');
  int fd = ::mkstemp(buf.data());
  if (fd < 0) fail(path, "creating a temporary file in " + dir.string(), errno);
  const std::string tmp(buf.data());
  if (::fchmod(fd, new_file_mode()) != 0) {
    const int e = errno;
    ::close(fd);
    fail(path, "fchmod of the temporary", e, tmp);
  }
  if (const char* dev = std::getenv("LOTUS_FAULT_WRITE_DEVICE"); dev && *dev) {
    const int d = ::open(dev, O_WRONLY);
    if (d < 0 || ::dup2(d, fd) < 0) {
      const int e = errno;
      ::close(fd);
      fail(path, std::string("opening the fault device ") + dev, e, tmp);
    }
    ::close(d);
  }
  fd_ = fd;
  tmp_ = tmp;
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink(tmp_.c_str());
  }
}

void AtomicFile::write_all(std::string_view data) {
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd_, data.data() + done, data.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(std::exchange(fd_, -1));
      fail(path_, "write", e, tmp_);
    }
    done += std::size_t(n);
  }
}

void AtomicFile::append(std::string_view data) {
  // Buffered to about 1 MiB: few system calls, bounded memory; a larger piece is written as it is.
  constexpr std::size_t kChunk = std::size_t(1) << 20;
  if (buf_.size() + data.size() <= kChunk) {
    buf_.append(data);
    return;
  }
  write_all(buf_);
  buf_.clear();
  if (data.size() > kChunk)
    write_all(data);
  else
    buf_.append(data);
}

void AtomicFile::commit() {
  write_all(buf_);
  buf_.clear();
  const fs::path dir = path_.has_parent_path() ? path_.parent_path() : fs::path(".");
  const int fd = std::exchange(fd_, -1);
  // fsync: the data is on disk before the rename makes it visible under the real name. EINVAL is
  // what a device without sync (the fault device) answers; a regular file never does.
  if (::fsync(fd) != 0 && errno != EINVAL) {
    const int e = errno;
    ::close(fd);
    fail(path_, "fsync", e, tmp_);
  }
  if (::close(fd) != 0) fail(path_, "close", errno, tmp_);
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) fail(path_, "rename of " + tmp_, errno, tmp_);
  // The rename is durable once the folder's entry is: fsync the folder (best effort: some file
  // systems refuse to fsync a folder, which loses nothing already written).
  if (const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY); dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

void write_file_atomic(const fs::path& path, std::string_view content) {
  AtomicFile f(path);
  f.append(content);
  f.commit();
}

}  // namespace lotus::studies
