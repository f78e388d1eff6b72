// Little helpers to write and read plain binary data with bounds checks, for checkpoints and
// weight files: a truncated or short input is an error, never a read past the end.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace e2dc {

// Where a streaming ByteWriter sends its bytes (a file: util/container_file.h's ContainerStream).
// A false return stops the writer: later puts are dropped and ok() turns false.
class ByteSink {
 public:
  virtual ~ByteSink() = default;
  virtual bool write(const char* data, size_t n) = 0;
};

// Plain data appended in the machine's byte order. In memory (the default) bytes() is everything
// written; streaming (a sink), bytes gather in a buffer of `chunk` bytes that goes to the sink
// when full, and an array of a chunk or more goes to it straight from the caller's memory, so a
// payload of any size costs one chunk and no copy of the large arrays. flush() sends the rest.
class ByteWriter {
 public:
  ByteWriter() = default;
  explicit ByteWriter(ByteSink* sink, size_t chunk = size_t(1) << 20) : sink_(sink), chunk_(chunk) {
    buf_.reserve(chunk_);
  }

  template <class P>
  void put(const P& v) {
    static_assert(std::is_trivially_copyable<P>::value, "plain data only");
    const char* p = reinterpret_cast<const char*>(&v);
    buf_.insert(buf_.end(), p, p + sizeof(P));
    if (sink_ && buf_.size() >= chunk_) flush();
  }
  // n values without a length (the length written before, as putArray does).
  template <class P>
  void putRaw(const P* data, size_t n) {
    static_assert(std::is_trivially_copyable<P>::value, "plain data only");
    const char* p = reinterpret_cast<const char*>(data);
    const size_t bytes = n * sizeof(P);
    if (bytes == 0) return;
    if (sink_ && bytes >= chunk_) {
      if (flush()) send(p, bytes);
      return;
    }
    buf_.insert(buf_.end(), p, p + bytes);
    if (sink_ && buf_.size() >= chunk_) flush();
  }
  template <class P>
  void putArray(const P* data, size_t n) {
    put<uint64_t>(n);
    putRaw(data, n);
  }
  template <class V>
  void putVector(const V& v) {
    putArray(v.data(), v.size());
  }
  void putString(const std::string& s) { putArray(s.data(), s.size()); }
  // Bytes of another writer (or any buffer), as they are.
  void putBytes(const std::vector<char>& b) { putRaw(b.data(), b.size()); }

  // Streaming: sends the buffered bytes; false once the sink has refused anything.
  bool flush() {
    if (sink_ && !buf_.empty()) {
      send(buf_.data(), buf_.size());
      buf_.clear();
    }
    return ok_;
  }
  bool ok() const { return ok_; }
  // In memory: everything written. Streaming: what is not yet sent.
  const std::vector<char>& bytes() const { return buf_; }
  std::vector<char>& bytes() { return buf_; }

 private:
  void send(const char* p, size_t n) {
    if (ok_) ok_ = sink_->write(p, n);
  }

  std::vector<char> buf_;
  ByteSink* sink_ = nullptr;
  size_t chunk_ = 0;
  bool ok_ = true;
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

// FNV-1a 64-bit hash, the checksum of checkpoint payloads. Continued over pieces by passing the
// previous result as `h`: fnv1a64(b, nb, fnv1a64(a, na)) hashes a then b.
constexpr uint64_t kFnv1a64Start = 0xcbf29ce484222325ULL;
inline uint64_t fnv1a64(const char* data, size_t n, uint64_t h = kFnv1a64Start) {
  for (size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 0x100000001b3ULL;
  }
  return h;
}

}  // namespace e2dc
