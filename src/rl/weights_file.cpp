#include "e2dc/rl/weights_file.h"

#include "e2dc/util/binary_io.h"
#include "e2dc/util/container_file.h"

namespace e2dc {
namespace rl {

namespace {
constexpr ContainerKind kWeights{"E2DCWGHT", kWeightsFormatVersion, "weights file"};
constexpr uint64_t kMaxTensors = 1 << 16;
constexpr size_t kMaxWeightsBytes = size_t(1) << 32;
}  // namespace

std::vector<char> encodeWeights(const WeightSnapshot& snap) {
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
  return encodeContainer(kWeights, p.bytes().data(), p.bytes().size());
}

bool decodeWeights(const char* data, size_t size, WeightSnapshot* snap, std::string* error) {
  const char* payload = nullptr;
  size_t bytes = 0;
  if (!decodeContainer(kWeights, data, size, &payload, &bytes, error)) return false;
  auto fail = [&](const char* s) {
    if (error) *error = s;
    return false;
  };
  ByteReader r(payload, bytes);
  WeightSnapshot s;
  uint64_t n = 0;
  if (!r.get(&s.version) || !r.get(&n)) return fail("corrupt: truncated header");
  if (n > kMaxTensors) return fail("corrupt: implausible tensor count");
  s.layout.resize(n);
  for (auto& t : s.layout) {
    int32_t rows = 0, cols = 0;
    uint64_t off = 0;
    if (!r.getString(&t.name, 4096) || !r.get(&rows) || !r.get(&cols) || !r.get(&off))
      return fail("corrupt: truncated layout");
    if (rows < 0 || cols < 0) return fail("corrupt: negative tensor shape");
    t.rows = rows;
    t.cols = cols;
    t.offset = off;
  }
  if (!r.getVector(&s.data, bytes / sizeof(float))) return fail("corrupt: truncated data");
  if (r.remaining() != 0) return fail("corrupt: trailing bytes after the data");
  *snap = std::move(s);
  return true;
}

bool saveWeightsFile(const std::string& path, const WeightSnapshot& snap, std::string* error) {
  return writeFileAtomically(path, encodeWeights(snap), error);
}

bool loadWeightsFile(const std::string& path, WeightSnapshot* snap, std::string* error) {
  std::vector<char> bytes;
  std::string why;
  if (!readWholeFile(path, kMaxWeightsBytes, &bytes, &why) ||
      !decodeWeights(bytes.data(), bytes.size(), snap, &why)) {
    if (error) *error = "weights file '" + path + "': " + why;
    return false;
  }
  return true;
}

}  // namespace rl
}  // namespace e2dc
