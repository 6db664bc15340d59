#pragma once
// SHA-256 (FIPS 180-4) of a string or a file, as 64 lower-case hex digits. Used for provenance
// (manifest.json: inputs, data files, outputs) and for the results store's case keys. The digest
// is computed by OpenSSL's EVP interface (libcrypto), not by code of our own.
#include <string>
#include <string_view>

namespace lotus::studies {

/// A SHA-256 digest fed piece by piece (a hash of more text than one wants in memory: the key
/// list of a merged study). hex() ends it; update() after hex() is an error.
class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;
  void update(std::string_view data);
  std::string hex();

 private:
  void* ctx_ = nullptr;  // OpenSSL's EVP_MD_CTX (not named here: callers need no OpenSSL header)
};

/// SHA-256 of the bytes of `data`, 64 lower-case hex digits.
std::string sha256_hex(std::string_view data);

/// SHA-256 of the file's bytes, read in blocks (any size). Throws lotus::InputError naming the
/// file and the OS reason when it cannot be opened or read.
std::string sha256_file_hex(const std::string& path);

}  // namespace lotus::studies
