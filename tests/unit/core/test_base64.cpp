// Base64 (core/base64.hpp): the test vectors of RFC 4648 section 10, and every byte value
// through a decoder written here from the RFC (a round trip of all lengths 0..300).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "mogras/core/base64.hpp"

using mogras::base64_encode;

namespace {

std::string enc(const std::string& s) {
  return base64_encode(
      std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()));
}

std::vector<std::uint8_t> decode(const std::string& s) {
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<std::uint8_t> out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (const char c : s) {
    if (c == '=') break;
    const auto v = alphabet.find(c);
    EXPECT_NE(v, std::string::npos) << "character " << int(c);
    acc = (acc << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((acc >> bits) & 0xff));
    }
  }
  return out;
}

}  // namespace

TEST(Base64, Rfc4648Vectors) {
  EXPECT_EQ(enc(""), "");
  EXPECT_EQ(enc("f"), "Zg==");
  EXPECT_EQ(enc("fo"), "Zm8=");
  EXPECT_EQ(enc("foo"), "Zm9v");
  EXPECT_EQ(enc("foob"), "Zm9vYg==");
  EXPECT_EQ(enc("fooba"), "Zm9vYmE=");
  EXPECT_EQ(enc("foobar"), "Zm9vYmFy");
}

TEST(Base64, EveryByteRoundTripsAtEveryLength) {
  for (std::size_t n = 0; n <= 300; ++n) {
    std::vector<std::uint8_t> b(n);
    for (std::size_t k = 0; k < n; ++k) b[k] = static_cast<std::uint8_t>((k * 97 + n) & 0xff);
    const std::string s = base64_encode(b);
    EXPECT_EQ(s.size(), (n + 2) / 3 * 4);
    EXPECT_EQ(decode(s), b) << n;
  }
}
