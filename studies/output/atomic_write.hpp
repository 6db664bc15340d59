#pragma once
// Checked atomic writes of output files (studies/output/README.md). A file is written to a
// temporary file in the same folder (same file system, so the rename is atomic), every write(2)
// checked, then fsync'ed, closed (close checked) and renamed over the target; the folder is
// fsync'ed so that the rename itself survives a crash. A reader therefore sees the old file whole
// or the new file whole, never a truncated one. On any failure the temporary is removed, the old
// file (if any) is untouched, and OutputError names the file and the OS reason.
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace lotus::studies {

/// An output could not be written (full disk, read-only or missing folder, a path through a
/// regular file, a lock held by another run...). The message names the file and the OS reason;
/// `lotus` prints it and exits 1.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes `content` to `path` atomically as described above. The folder must exist.
///
/// Test hook: when the environment variable LOTUS_FAULT_WRITE_DEVICE names a device (a test sets
/// it to /dev/full, where every write fails with ENOSPC, also for root), the temporary file's
/// descriptor is replaced by that device after the temporary is created, so the real error path
/// runs (write fails, the temporary is removed, nothing is renamed). Never set in normal use.
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

/// The same written piece by piece (an output larger than one wants in memory: sweep.csv of a
/// merged study). The temporary is created by the constructor; append() buffers and writes
/// (every write checked); commit() flushes, fsyncs, closes and renames as above. Destroyed
/// without commit() (an exception on the way), it removes the temporary and replaces nothing.
/// Every failure is an OutputError naming the file.
class AtomicFile {
 public:
  explicit AtomicFile(const std::filesystem::path& path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  void append(std::string_view data);
  void commit();

 private:
  void write_all(std::string_view data);
  std::filesystem::path path_;
  std::string tmp_;
  std::string buf_;
  int fd_ = -1;
};

/// The prefix and suffix of write_file_atomic's temporaries: ".<name>.lotus-tmp-XXXXXX". A crashed
/// run can leave one; the output-folder policy removes them under --overwrite.
bool is_atomic_temporary(const std::string& file_name);

}  // namespace lotus::studies
