#include "quadmc/io/sha256.hpp"

#include <gtest/gtest.h>

#include <string>

namespace quadmc::io {
namespace {

// Known answers from FIPS 180-4 / NIST CSRC examples (SHA256.pdf).
TEST(Sha256, MatchesTheNistExamples) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  // One million 'a': many blocks, length field beyond one byte.
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, PaddingBoundaries) {
  // 55, 56 and 64 bytes straddle the one-block/two-block padding boundary; all must differ.
  const auto a = sha256_hex(std::string(55, 'x'));
  const auto b = sha256_hex(std::string(56, 'x'));
  const auto c = sha256_hex(std::string(64, 'x'));
  EXPECT_NE(a, b);
  EXPECT_NE(b, c);
  EXPECT_EQ(a.size(), 64u);
}

}  // namespace
}  // namespace quadmc::io
