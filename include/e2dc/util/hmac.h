// HMAC-SHA256 (RFC 2104 / FIPS 198-1) for signing weight pushes and transitions with a shared
// secret, a constant-time tag comparison and random bytes from OpenSSL's generator. OpenSSL 3's
// EVP_MAC API does the work; no OpenSSL type appears here, so users of the core need no OpenSSL
// headers.
//
// The typed put* helpers fix one byte encoding (little-endian integers, IEEE 754 float bits, a u64
// length before every string and array), so that a tag covers exactly one sequence of fields: "ab"
// + "c" and "a" + "bc" sign differently. Signer and verifier must put the same fields in the same
// order.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace e2dc {

constexpr size_t kTagBytes = 32;
using Tag = std::array<uint8_t, kTagBytes>;

// A shared secret. Key files (util/key_file.h) hold 16 to 64 bytes; HMAC itself takes any length.
struct Key {
  std::vector<uint8_t> bytes;
};

class Hmac {
 public:
  // Throws std::runtime_error naming OpenSSL's complaint if HMAC-SHA256 cannot be set up (a
  // provider configuration without SHA-256, out of memory).
  explicit Hmac(const Key& key);
  Hmac(const void* key, size_t size);
  ~Hmac();
  Hmac(Hmac&& other) noexcept;
  Hmac& operator=(Hmac&& other) noexcept;
  Hmac(const Hmac&) = delete;
  Hmac& operator=(const Hmac&) = delete;

  // Raw bytes, no length prefix.
  Hmac& update(const void* data, size_t size);

  // One field each, in the fixed encoding above.
  Hmac& putU32(uint32_t v);
  Hmac& putU64(uint64_t v);
  Hmac& putBool(bool v);  // one byte, 0 or 1
  Hmac& putFloat(float v);
  Hmac& putFloats(const float* v, size_t count);  // u64 count | count float bit patterns
  Hmac& putString(const char* s, size_t size);    // u64 size | bytes
  Hmac& putString(const std::string& s) { return putString(s.data(), s.size()); }

  // The tag of everything put since construction or the last finish(). The signer is then ready
  // for the next message with the same key, so one Hmac signs many messages without allocating.
  Tag finish();

 private:
  void start();
  void* ctx_ = nullptr;  // EVP_MAC_CTX
};

// Constant-time equality (CRYPTO_memcmp): the time taken does not depend on where tags differ.
bool constantTimeEqual(const void* a, const void* b, size_t size);
// A tag received as bytes (a message's uint8[]) against the expected one; false for any size
// other than kTagBytes.
bool tagMatches(const Tag& expected, const uint8_t* received, size_t size);

// Cryptographically secure random bytes (RAND_bytes); false with *error if the generator failed.
bool randomBytes(void* out, size_t size, std::string* error);
// A random, non-zero 64-bit id (a learner's run id, a nonce). Throws std::runtime_error if the
// generator failed.
uint64_t randomId();

}  // namespace e2dc
