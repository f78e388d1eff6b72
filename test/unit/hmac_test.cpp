// Tests of HMAC-SHA256 against RFC 4231's test vectors, of the incremental and typed inputs, the
// constant-time comparison and the random bytes.
#include "e2dc/util/hmac.h"

#include <gtest/gtest.h>

#include <cstring>
#include <set>
#include <string>
#include <vector>

namespace e2dc {
namespace {

std::vector<uint8_t> fromHex(const std::string& hex) {
  std::vector<uint8_t> out;
  for (size_t i = 0; i + 1 < hex.size(); i += 2)
    out.push_back(static_cast<uint8_t>(std::stoi(hex.substr(i, 2), nullptr, 16)));
  return out;
}

std::string toHex(const uint8_t* p, size_t n) {
  static const char d[] = "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < n; ++i) {
    s += d[p[i] >> 4];
    s += d[p[i] & 15];
  }
  return s;
}

std::string toHex(const Tag& t) {
  return toHex(t.data(), t.size());
}

Tag oneShot(const std::vector<uint8_t>& key, const std::string& data) {
  Hmac mac(key.data(), key.size());
  mac.update(data.data(), data.size());
  return mac.finish();
}

struct Vector {
  std::vector<uint8_t> key;
  std::string data;
  std::string tag;  // hex; test case 5 gives only the first 128 bits
};

// RFC 4231, section 4 (HMAC-SHA-256 results of test cases 1 to 7).
std::vector<Vector> rfc4231() {
  const std::string aa131(131, '\xaa');
  return {
      {std::vector<uint8_t>(20, 0x0b), "Hi There",
       "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7"},
      {{'J', 'e', 'f', 'e'},
       "what do ya want for nothing?",
       "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843"},
      {std::vector<uint8_t>(20, 0xaa), std::string(50, '\xdd'),
       "773ea91e36800e46854db8ebd09181a72959098b3ef8c122d9635514ced565fe"},
      {fromHex("0102030405060708090a0b0c0d0e0f10111213141516171819"), std::string(50, '\xcd'),
       "82558a389a443c0ea4cc819899f2083a85f0faa3e578f8077a2e3ff46729665b"},
      {std::vector<uint8_t>(20, 0x0c), "Test With Truncation", "a3b6167473100ee06e0c796c2955552b"},
      {std::vector<uint8_t>(131, 0xaa), "Test Using Larger Than Block-Size Key - Hash Key First",
       "60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54"},
      {std::vector<uint8_t>(131, 0xaa),
       "This is a test using a larger than block-size key and a larger than block-size data. "
       "The key needs to be hashed before being used by the HMAC algorithm.",
       "9b09ffa71b942fcb27635fbcd5b0e944bfdc63644f0713938a7f51535c3a35e2"},
  };
}

TEST(Hmac, Rfc4231TestVectors) {
  int n = 1;
  for (const Vector& v : rfc4231()) {
    const std::string got = toHex(oneShot(v.key, v.data));
    EXPECT_EQ(got.substr(0, v.tag.size()), v.tag) << "RFC 4231 test case " << n;
    ++n;
  }
}

TEST(Hmac, KeyStructGivesTheSameTag) {
  const Vector v = rfc4231()[1];
  Key key{v.key};
  Hmac mac(key);
  mac.update(v.data.data(), v.data.size());
  EXPECT_EQ(toHex(mac.finish()), v.tag);
}

TEST(Hmac, UpdatesInPiecesEqualOneUpdate) {
  const Vector v = rfc4231()[6];
  Hmac mac(v.key.data(), v.key.size());
  for (size_t i = 0; i < v.data.size(); i += 7)
    mac.update(v.data.data() + i, std::min<size_t>(7, v.data.size() - i));
  mac.update(nullptr, 0);  // an empty piece changes nothing
  EXPECT_EQ(toHex(mac.finish()), v.tag);
}

// finish() leaves the signer ready for the next message with the same key.
TEST(Hmac, FinishStartsTheNextMessage) {
  const Vector v = rfc4231()[0];
  Hmac mac(v.key.data(), v.key.size());
  for (int round = 0; round < 3; ++round) {
    mac.update(v.data.data(), v.data.size());
    EXPECT_EQ(toHex(mac.finish()), v.tag) << "round " << round;
  }
  // A message with nothing in it has its own, fixed tag.
  const Tag empty1 = mac.finish();
  const Tag empty2 = mac.finish();
  EXPECT_EQ(empty1, empty2);
  EXPECT_NE(toHex(empty1), v.tag);
}

TEST(Hmac, MovedSignerKeepsItsKeyAndTheOldOneRefuses) {
  const Vector v = rfc4231()[1];
  Hmac a(v.key.data(), v.key.size());
  Hmac b(std::move(a));
  b.update(v.data.data(), v.data.size());
  EXPECT_EQ(toHex(b.finish()), v.tag);
  EXPECT_THROW(a.finish(), std::logic_error);  // NOLINT(bugprone-use-after-move)
}

TEST(Hmac, TypedInputsHaveAFixedLittleEndianEncoding) {
  const std::vector<uint8_t> key(32, 7);
  Hmac typed(key.data(), key.size());
  typed.putU32(0x04030201u).putU64(0x0807060504030201ull).putBool(true).putFloat(1.0f);
  const float f[2] = {-2.0f, 0.5f};
  typed.putFloats(f, 2).putString(std::string("ab"));

  const uint8_t raw[] = {1,    2,    3,    4,                                        // u32
                         1,    2,    3,    4,    5,    6,    7,    8,                // u64
                         1,                                                          // bool
                         0x00, 0x00, 0x80, 0x3f,                                     // 1.0f
                         2,    0,    0,    0,    0,    0,    0,    0,                // count
                         0x00, 0x00, 0x00, 0xc0, 0x00, 0x00, 0x00, 0x3f,             // -2, 0.5
                         2,    0,    0,    0,    0,    0,    0,    0,    'a', 'b'};  // "ab"
  Hmac plain(key.data(), key.size());
  plain.update(raw, sizeof raw);
  EXPECT_EQ(typed.finish(), plain.finish());
}

// The length prefixes keep field boundaries: moving a byte between two strings changes the tag.
TEST(Hmac, LengthPrefixesMakeConcatenationsUnambiguous) {
  const std::vector<uint8_t> key(32, 1);
  Hmac mac(key.data(), key.size());
  const Tag abC = mac.putString("ab").putString("c").finish();
  const Tag aBc = mac.putString("a").putString("bc").finish();
  const Tag abc = mac.putString("abc").putString("").finish();
  EXPECT_NE(abC, aBc);
  EXPECT_NE(abC, abc);
  EXPECT_NE(aBc, abc);
  const float one[1] = {1.0f}, two[2] = {1.0f, 2.0f};
  const float rest[1] = {2.0f};
  const Tag split = mac.putFloats(one, 1).putFloats(rest, 1).finish();
  const Tag joined = mac.putFloats(two, 2).putFloats(nullptr, 0).finish();
  EXPECT_NE(split, joined);
}

TEST(Hmac, DifferentKeysGiveDifferentTags) {
  const std::vector<uint8_t> k1(32, 1), k2(32, 2);
  EXPECT_NE(oneShot(k1, "message"), oneShot(k2, "message"));
  EXPECT_EQ(oneShot(k1, "message"), oneShot(k1, "message"));
}

TEST(Hmac, ConstantTimeCompare) {
  const std::vector<uint8_t> key(32, 3);
  const Tag t = oneShot(key, "x");
  Tag u = t;
  EXPECT_TRUE(constantTimeEqual(t.data(), u.data(), t.size()));
  EXPECT_TRUE(tagMatches(t, u.data(), u.size()));
  for (size_t i : {size_t(0), size_t(17), kTagBytes - 1}) {
    u = t;
    u[i] ^= 0x80;
    EXPECT_FALSE(constantTimeEqual(t.data(), u.data(), t.size())) << "byte " << i;
    EXPECT_FALSE(tagMatches(t, u.data(), u.size())) << "byte " << i;
  }
  // A received tag of another length never matches, not even a prefix of the right one.
  EXPECT_FALSE(tagMatches(t, t.data(), 16));
  EXPECT_FALSE(tagMatches(t, t.data(), 0));
  EXPECT_FALSE(tagMatches(t, nullptr, kTagBytes));
}

TEST(Hmac, RandomBytesAndIds) {
  std::string error;
  uint8_t a[64] = {}, b[64] = {};
  ASSERT_TRUE(randomBytes(a, sizeof a, &error)) << error;
  ASSERT_TRUE(randomBytes(b, sizeof b, &error)) << error;
  EXPECT_NE(std::memcmp(a, b, sizeof a), 0);
  ASSERT_TRUE(randomBytes(nullptr, 0, &error)) << error;
  std::set<uint64_t> ids;
  for (int i = 0; i < 100; ++i) {
    const uint64_t id = randomId();
    EXPECT_NE(id, 0u);
    ids.insert(id);
  }
  EXPECT_EQ(ids.size(), 100u);
}

}  // namespace
}  // namespace e2dc
