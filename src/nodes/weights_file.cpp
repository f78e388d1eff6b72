#include "weights_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

#include "e2dc/util/binary_io.h"

namespace e2dc {
namespace nodes {

namespace {
constexpr char kMagic[8] = {'E', '2', 'D', 'C', 'W', 'G', 'H', 'T'};
constexpr uint32_t kFormat = 1;
constexpr size_t kHeader = 8 + 4 + 8 + 8;
}  // namespace

bool saveWeightsFile(const std::string& path, const rl::WeightSnapshot& snap, std::string* error) {
  ByteWriter p;
  p.put<uint64_t>(snap.version);
  p.put<uint64_t>(snap.layout.size());
  for (const auto& t : snap.layout) {
    p.putString(t.name);
    p.put<int32_t>(t.rows);
    p.put<int32_t>(t.cols);
    p.put<uint64_t>(t.offset);
  }
  p.putVector(snap.data);
  ByteWriter h;
  for (char c : kMagic) h.put(c);
  h.put<uint32_t>(kFormat);
  h.put<uint64_t>(p.bytes().size());
  h.put<uint64_t>(fnv1a64(p.bytes().data(), p.bytes().size()));
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      *error = "cannot write '" + tmp + "': " + std::strerror(errno);
      return false;
    }
    out.write(h.bytes().data(), static_cast<std::streamsize>(h.bytes().size()));
    out.write(p.bytes().data(), static_cast<std::streamsize>(p.bytes().size()));
    if (!out.good()) {
      *error = "writing '" + tmp + "' failed";
      return false;
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    *error = "cannot rename '" + tmp + "' to '" + path + "': " + std::strerror(errno);
    return false;
  }
  return true;
}

bool loadWeightsFile(const std::string& path, rl::WeightSnapshot* snap, std::string* error) {
  auto fail = [&](const std::string& s) {
    *error = "weights file '" + path + "': " + s;
    return false;
  };
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(std::string("cannot open: ") + std::strerror(errno));
  std::vector<char> f((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (f.size() < kHeader || std::memcmp(f.data(), kMagic, 8) != 0)
    return fail("not an e2dc weights file");
  ByteReader h(f.data() + 8, kHeader - 8);
  uint32_t format = 0;
  uint64_t bytes = 0, sum = 0;
  h.get(&format);
  h.get(&bytes);
  h.get(&sum);
  if (format != kFormat) return fail("format " + std::to_string(format) + ", expected 1");
  if (bytes != f.size() - kHeader) return fail("truncated or corrupt (payload size)");
  if (fnv1a64(f.data() + kHeader, bytes) != sum) return fail("corrupt (checksum)");
  ByteReader r(f.data() + kHeader, bytes);
  rl::WeightSnapshot s;
  uint64_t n = 0;
  if (!r.get(&s.version) || !r.get(&n) || n > (1u << 20)) return fail("corrupt header");
  s.layout.resize(n);
  for (auto& t : s.layout) {
    int32_t rows = 0, cols = 0;
    uint64_t off = 0;
    if (!r.getString(&t.name, 4096) || !r.get(&rows) || !r.get(&cols) || !r.get(&off))
      return fail("corrupt layout");
    t.rows = rows;
    t.cols = cols;
    t.offset = off;
  }
  if (!r.getVector(&s.data, bytes / sizeof(float)) || r.remaining() != 0)
    return fail("corrupt data");
  *snap = std::move(s);
  return true;
}

}  // namespace nodes
}  // namespace e2dc
