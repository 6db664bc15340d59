// SHA-256 helper (studies/output/sha256.hpp) against the published test vectors of FIPS 180-2
// (NIST, "Secure Hash Standard", 2002, Appendix B: B.1 "abc", B.2 the 448-bit message, B.3 one
// million 'a'). A digest is exact: the tolerance is equality of all 64 hex digits.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include <unistd.h>

#include "core/errors/input_error.hpp"
#include "studies/output/sha256.hpp"

namespace {
namespace fs = std::filesystem;
using lotus::studies::sha256_file_hex;
using lotus::studies::sha256_hex;

const std::string kMillionA(1000000, 'a');

TEST(Sha256, Fips180_2_B1_abc) {
  const std::string h = sha256_hex("abc");
  std::printf("sha256(\"abc\") = %s\n", h.c_str());
  // FIPS 180-2 Appendix B.1.
  EXPECT_EQ(h, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Sha256, Fips180_2_B2_448BitMessage) {
  const std::string h = sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq");
  std::printf("sha256(448-bit message) = %s\n", h.c_str());
  // FIPS 180-2 Appendix B.2.
  EXPECT_EQ(h, "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256, Fips180_2_B3_OneMillionA) {
  const std::string h = sha256_hex(kMillionA);
  std::printf("sha256(10^6 x 'a') = %s\n", h.c_str());
  // FIPS 180-2 Appendix B.3.
  EXPECT_EQ(h, "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, FedInPiecesEqualsPublishedDigest) {
  // The streaming digest (lotus merge hashes a study's key list as it reads it): one million 'a'
  // fed in 1,000 pieces of 1,000 must give FIPS 180-2 B.3's digest, and "abc" fed as "a", "",
  // "bc" B.1's (exact: all 64 hex digits).
  lotus::studies::Sha256 d;
  for (int k = 0; k < 1000; ++k) d.update(std::string_view(kMillionA).substr(0, 1000));
  const std::string h = d.hex();
  lotus::studies::Sha256 abc;
  for (const char* piece : {"a", "", "bc"}) abc.update(piece);
  const std::string h_abc = abc.hex();
  std::printf("sha256 in pieces: 10^6 x 'a' = %s, \"abc\" = %s\n", h.c_str(), h_abc.c_str());
  EXPECT_EQ(h, "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  EXPECT_EQ(h_abc, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Sha256, FileReadInBlocksEqualsPublishedDigest) {
  // One million 'a' on disk: 15+ blocks of the 64 KiB read buffer, so the block loop is exercised;
  // the digest must be FIPS 180-2 B.3's. An empty file gives the digest of the empty message
  // (FIPS 180-4 examples, "SHA256 ShortMsg" Len = 0 of NIST's CAVP: e3b0c442...).
  const fs::path dir = fs::temp_directory_path() / ("lotus_sha256_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  {
    std::ofstream(dir / "a.bin", std::ios::binary) << kMillionA;
    std::ofstream(dir / "empty.bin", std::ios::binary);
  }
  const std::string h = sha256_file_hex((dir / "a.bin").string());
  const std::string e = sha256_file_hex((dir / "empty.bin").string());
  std::printf("sha256(file of 10^6 'a') = %s\nsha256(empty file) = %s\n", h.c_str(), e.c_str());
  EXPECT_EQ(h, "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  EXPECT_EQ(e, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  fs::remove_all(dir);
}

TEST(Sha256, MissingFileIsInputErrorNamingFileAndReason) {
  const std::string path = "/nonexistent-lotus-dir/none.toml";
  try {
    sha256_file_hex(path);
    FAIL() << "no error for a missing file";
  } catch (const lotus::InputError& e) {
    std::printf("%s\n", e.what());
    EXPECT_EQ(e.value(), path);
    EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos);
  }
}

}  // namespace
