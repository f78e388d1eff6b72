#include "e2dc/rl/checkpoint.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

#include "e2dc/util/binary_io.h"

namespace e2dc {
namespace rl {

namespace {
constexpr char kMagic[8] = {'E', '2', 'D', 'C', 'C', 'K', 'P', 'T'};
constexpr size_t kHeaderBytes = 8 + 4 + 4 + 8 + 8;
constexpr size_t kMaxExtra = size_t(1) << 30;
}  // namespace

bool saveCheckpoint(const std::string& path, const Learner<float>& learner,
                    const ReplayBuffer& replay, const std::vector<char>& extra,
                    std::string* error) {
  ByteWriter payload;
  learner.save(payload);
  replay.save(payload);
  payload.putVector(extra);
  const std::vector<char>& p = payload.bytes();
  ByteWriter header;
  for (char c : kMagic) header.put(c);
  header.put<uint32_t>(kCheckpointFormatVersion);
  header.put<uint32_t>(0);
  header.put<uint64_t>(p.size());
  header.put<uint64_t>(fnv1a64(p.data(), p.size()));

  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      if (error) *error = "cannot write checkpoint '" + tmp + "': " + std::strerror(errno);
      return false;
    }
    out.write(header.bytes().data(), static_cast<std::streamsize>(header.bytes().size()));
    out.write(p.data(), static_cast<std::streamsize>(p.size()));
    if (!out.good()) {
      if (error) *error = "writing checkpoint '" + tmp + "' failed";
      return false;
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    if (error) *error = "cannot rename '" + tmp + "' to '" + path + "': " + std::strerror(errno);
    return false;
  }
  return true;
}

bool loadCheckpoint(const std::string& path, Learner<float>* learner, ReplayBuffer* replay,
                    std::vector<char>* extra, std::string* error) {
  auto fail = [&](const std::string& s) {
    if (error) *error = "checkpoint '" + path + "': " + s;
    return false;
  };
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(std::string("cannot open: ") + std::strerror(errno));
  std::vector<char> file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (file.size() < kHeaderBytes)
    return fail("truncated: " + std::to_string(file.size()) + " bytes is shorter than the header");
  if (std::memcmp(file.data(), kMagic, 8) != 0) return fail("not an e2dc checkpoint (bad magic)");
  ByteReader h(file.data() + 8, kHeaderBytes - 8);
  uint32_t version = 0, reserved = 0;
  uint64_t bytes = 0, checksum = 0;
  h.get(&version);
  h.get(&reserved);
  h.get(&bytes);
  h.get(&checksum);
  if (version != kCheckpointFormatVersion) {
    return fail("format version " + std::to_string(version) + ", this build reads version " +
                std::to_string(kCheckpointFormatVersion));
  }
  const size_t have = file.size() - kHeaderBytes;
  if (bytes != have) {
    return fail((bytes > have ? "truncated: header promises " : "corrupt: header promises ") +
                std::to_string(bytes) + " payload bytes, file has " + std::to_string(have));
  }
  const char* payload = file.data() + kHeaderBytes;
  if (fnv1a64(payload, have) != checksum) return fail("corrupt: checksum mismatch");
  std::string why;
  // Validate every section first, then apply: a refused file changes nothing.
  for (bool validateOnly : {true, false}) {
    ByteReader r(payload, have);
    if (!learner->load(r, &why, validateOnly)) return fail(why);
    if (!replay->load(r, &why, validateOnly)) return fail(why);
    std::vector<char> x;
    if (!r.getVector(&x, kMaxExtra)) return fail("trainer section is truncated");
    if (r.remaining() != 0) return fail("corrupt: trailing bytes after the last section");
    if (!validateOnly && extra) *extra = std::move(x);
  }
  return true;
}

}  // namespace rl
}  // namespace e2dc
