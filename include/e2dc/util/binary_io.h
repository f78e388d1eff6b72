// Little helpers to write and read plain binary data with bounds checks, for checkpoints and
// weight files: a truncated or short input is an error, never a read past the end.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace e2dc {

class ByteWriter {
 public:
  template <class P>
  void put(const P& v) {
    static_assert(std::is_trivially_copyable<P>::value, "plain data only");
    const char* p = reinterpret_cast<const char*>(&v);
    buf_.insert(buf_.end(), p, p + sizeof(P));
  }
  template <class P>
  void putArray(const P* data, size_t n) {
    put<uint64_t>(n);
    const char* p = reinterpret_cast<const char*>(data);
    buf_.insert(buf_.end(), p, p + n * sizeof(P));
  }
  template <class V>
  void putVector(const V& v) {
    putArray(v.data(), v.size());
  }
  void putString(const std::string& s) { putArray(s.data(), s.size()); }
  const std::vector<char>& bytes() const { return buf_; }
  std::vector<char>& bytes() { return buf_; }

 private:
  std::vector<char> buf_;
};

class ByteReader {
 public:
  ByteReader(const char* data, size_t size) : p_(data), end_(data + size) {}

  bool ok() const { return ok_; }
  size_t remaining() const { return static_cast<size_t>(end_ - p_); }

  template <class P>
  bool get(P* v) {
    if (!ok_ || remaining() < sizeof(P)) return ok_ = false;
    std::memcpy(v, p_, sizeof(P));
    p_ += sizeof(P);
    return true;
  }
  // Reads an array written by putArray whose length must equal `expected`.
  template <class P>
  bool getArray(P* out, size_t expected) {
    uint64_t n = 0;
    if (!get(&n) || n != expected || remaining() < n * sizeof(P)) return ok_ = false;
    if (n) std::memcpy(out, p_, n * sizeof(P));  // out may be null when n is 0
    p_ += n * sizeof(P);
    return true;
  }
  template <class V>
  bool getVector(V* out, size_t limit) {
    using P = typename V::value_type;
    uint64_t n = 0;
    if (!get(&n) || n > limit || remaining() < n * sizeof(P)) return ok_ = false;
    out->resize(n);
    if (n) std::memcpy(out->data(), p_, n * sizeof(P));  // an empty vector's data() may be null
    p_ += n * sizeof(P);
    return true;
  }
  bool getString(std::string* s, size_t limit) {
    std::vector<char> v;
    if (!getVector(&v, limit)) return false;
    s->assign(v.begin(), v.end());
    return true;
  }

 private:
  const char* p_;
  const char* end_;
  bool ok_ = true;
};

// FNV-1a 64-bit hash, the checksum of checkpoint payloads.
inline uint64_t fnv1a64(const char* data, size_t n) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 0x100000001b3ULL;
  }
  return h;
}

}  // namespace e2dc
