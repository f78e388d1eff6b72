#include "e2dc/util/hmac.h"

#include <openssl/core_names.h>
#include <openssl/crypto.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/params.h>
#include <openssl/rand.h>

#include <cstring>
#include <stdexcept>

namespace e2dc {

namespace {

// OpenSSL's queued error, for messages that say why.
std::string opensslError(const char* what) {
  const unsigned long e = ERR_get_error();
  char buf[256] = "no OpenSSL error queued";
  if (e != 0) ERR_error_string_n(e, buf, sizeof buf);
  ERR_clear_error();
  return std::string(what) + " failed: " + buf;
}

// Fetching an algorithm searches the providers: once per process, not once per signer.
EVP_MAC* hmacAlgorithm() {
  static EVP_MAC* const mac = EVP_MAC_fetch(nullptr, "HMAC", nullptr);
  if (!mac) throw std::runtime_error(opensslError("HMAC-SHA256: EVP_MAC_fetch(\"HMAC\")"));
  return mac;
}

EVP_MAC_CTX* ctxOf(void* p) {
  return static_cast<EVP_MAC_CTX*>(p);
}

void storeU32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}

}  // namespace

Hmac::Hmac(const Key& key) : Hmac(key.bytes.data(), key.bytes.size()) {}

Hmac::Hmac(const void* key, size_t size) {
  EVP_MAC_CTX* ctx = EVP_MAC_CTX_new(hmacAlgorithm());
  if (!ctx) throw std::runtime_error(opensslError("HMAC-SHA256: EVP_MAC_CTX_new"));
  char digest[] = "SHA256";
  const OSSL_PARAM params[] = {OSSL_PARAM_construct_utf8_string(OSSL_MAC_PARAM_DIGEST, digest, 0),
                               OSSL_PARAM_construct_end()};
  // EVP_MAC_init refuses a NULL key even for size 0: point an empty key at something.
  static const uint8_t kEmpty = 0;
  if (!EVP_MAC_init(ctx, size ? static_cast<const unsigned char*>(key) : &kEmpty, size, params)) {
    EVP_MAC_CTX_free(ctx);
    throw std::runtime_error(opensslError("HMAC-SHA256: EVP_MAC_init"));
  }
  ctx_ = ctx;
}

Hmac::~Hmac() {
  EVP_MAC_CTX_free(ctxOf(ctx_));
}

Hmac::Hmac(Hmac&& other) noexcept : ctx_(other.ctx_) {
  other.ctx_ = nullptr;
}

Hmac& Hmac::operator=(Hmac&& other) noexcept {
  std::swap(ctx_, other.ctx_);
  return *this;
}

// A NULL key re-initialises with the key already set (the ipad/opad states are kept), which
// allocates nothing.
void Hmac::start() {
  if (!EVP_MAC_init(ctxOf(ctx_), nullptr, 0, nullptr))
    throw std::runtime_error(opensslError("HMAC-SHA256: EVP_MAC_init (restart with the same key)"));
}

Hmac& Hmac::update(const void* data, size_t size) {
  if (!ctx_) throw std::logic_error("Hmac::update on a moved-from signer");
  if (size && !EVP_MAC_update(ctxOf(ctx_), static_cast<const unsigned char*>(data), size))
    throw std::runtime_error(opensslError("HMAC-SHA256: EVP_MAC_update"));
  return *this;
}

Hmac& Hmac::putU32(uint32_t v) {
  uint8_t b[4];
  storeU32(b, v);
  return update(b, sizeof b);
}

Hmac& Hmac::putU64(uint64_t v) {
  uint8_t b[8];
  storeU32(b, static_cast<uint32_t>(v));
  storeU32(b + 4, static_cast<uint32_t>(v >> 32));
  return update(b, sizeof b);
}

Hmac& Hmac::putBool(bool v) {
  const uint8_t b = v ? 1 : 0;
  return update(&b, 1);
}

Hmac& Hmac::putFloat(float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return putU32(bits);
}

Hmac& Hmac::putFloats(const float* v, size_t count) {
  putU64(count);
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  return update(v, count * sizeof(float));  // the memory already is the encoding
#else
  uint8_t b[256];
  size_t fill = 0;
  for (size_t i = 0; i < count; ++i) {
    uint32_t bits;
    std::memcpy(&bits, v + i, sizeof bits);
    storeU32(b + fill, bits);
    fill += 4;
    if (fill == sizeof b) {
      update(b, fill);
      fill = 0;
    }
  }
  return update(b, fill);
#endif
}

Hmac& Hmac::putString(const char* s, size_t size) {
  putU64(size);
  return update(s, size);
}

Tag Hmac::finish() {
  if (!ctx_) throw std::logic_error("Hmac::finish on a moved-from signer");
  Tag tag;
  size_t n = 0;
  if (!EVP_MAC_final(ctxOf(ctx_), tag.data(), &n, tag.size()) || n != tag.size())
    throw std::runtime_error(opensslError("HMAC-SHA256: EVP_MAC_final"));
  start();
  return tag;
}

bool constantTimeEqual(const void* a, const void* b, size_t size) {
  return CRYPTO_memcmp(a, b, size) == 0;
}

bool tagMatches(const Tag& expected, const uint8_t* received, size_t size) {
  return size == expected.size() && received &&
         constantTimeEqual(expected.data(), received, expected.size());
}

bool randomBytes(void* out, size_t size, std::string* error) {
  auto* p = static_cast<unsigned char*>(out);
  // RAND_bytes takes an int count: ask in pieces.
  while (size > 0) {
    const int n = size > (1u << 30) ? (1 << 30) : static_cast<int>(size);
    if (RAND_bytes(p, n) != 1) {
      if (error) *error = opensslError("RAND_bytes");
      return false;
    }
    p += n;
    size -= static_cast<size_t>(n);
  }
  return true;
}

uint64_t randomId() {
  std::string error;
  uint64_t id = 0;
  // Zero stands for "no id" in messages; a zero draw (2^-64) is drawn again.
  while (id == 0)
    if (!randomBytes(&id, sizeof id, &error)) throw std::runtime_error(error);
  return id;
}

}  // namespace e2dc
