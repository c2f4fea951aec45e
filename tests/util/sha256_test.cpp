#include "util/sha256.h"

#include <string>

#include <gtest/gtest.h>

#include "tests/test_support.h"

namespace aplod {
namespace {

// FIPS 180-2, appendix B: the one-block and two-block messages, and the empty string.
TEST(Sha256, StandardTestVectors) {
  EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256Hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

// The file's digest is that of its bytes; a missing file is an error naming it.
TEST(Sha256, OfAFileIsOfItsBytes) {
  test::TempDir dir;
  const std::string path = dir.write("abc.txt", "abc");
  EXPECT_EQ(sha256File(path).value(), sha256Hex("abc"));
  auto missing = sha256File(dir.file("none.txt"));
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("none.txt: no such file"), std::string::npos) << missing.error().message;
}

}  // namespace
}  // namespace aplod
