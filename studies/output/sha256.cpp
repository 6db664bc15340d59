#include "studies/output/sha256.hpp"

#include <openssl/evp.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <vector>

#include "core/errors/input_error.hpp"

namespace lotus::studies {

namespace {
/// One digest in progress; the context is freed on every path (exceptions included).
class Digest {
 public:
  Digest() : ctx_(EVP_MD_CTX_new(), &EVP_MD_CTX_free) {
    if (!ctx_ || EVP_DigestInit_ex(ctx_.get(), EVP_sha256(), nullptr) != 1)
      throw std::runtime_error("sha256: OpenSSL could not start a SHA-256 digest");
  }
  void update(const void* data, std::size_t n) {
    if (n > 0 && EVP_DigestUpdate(ctx_.get(), data, n) != 1)
      throw std::runtime_error("sha256: OpenSSL EVP_DigestUpdate failed");
  }
  std::string hex() {
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned int len = 0;
    if (EVP_DigestFinal_ex(ctx_.get(), md, &len) != 1)
      throw std::runtime_error("sha256: OpenSSL EVP_DigestFinal_ex failed");
    static constexpr char kHex[] = "0123456789abcdef";
    std::string out(2 * std::size_t(len), '0');
    for (unsigned int k = 0; k < len; ++k) {
      out[2 * k] = kHex[md[k] >> 4];
      out[2 * k + 1] = kHex[md[k] & 0xF];
    }
    return out;
  }

 private:
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx_;
};
}  // namespace

Sha256::Sha256() : ctx_(new Digest()) {}
Sha256::~Sha256() { delete static_cast<Digest*>(ctx_); }
void Sha256::update(std::string_view data) { static_cast<Digest*>(ctx_)->update(data.data(), data.size()); }
std::string Sha256::hex() { return static_cast<Digest*>(ctx_)->hex(); }

std::string sha256_hex(std::string_view data) {
  Digest d;
  d.update(data.data(), data.size());
  return d.hex();
}

std::string sha256_file_hex(const std::string& path) {
  std::unique_ptr<std::FILE, decltype(&std::fclose)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f)
    throw InputError("sha256_file_hex", "file", path,
                     std::string("must be a readable file (") + std::strerror(errno) + ")");
  Digest d;
  std::vector<char> buf(1 << 16);
  for (;;) {
    const std::size_t n = std::fread(buf.data(), 1, buf.size(), f.get());
    d.update(buf.data(), n);
    if (n < buf.size()) {
      if (std::ferror(f.get()))
        throw InputError("sha256_file_hex", "file", path,
                         std::string("must be a readable file (read failed: ") + std::strerror(errno) + ")");
      break;
    }
  }
  return d.hex();
}

}  // namespace lotus::studies
