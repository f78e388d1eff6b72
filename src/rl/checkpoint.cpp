#include "e2dc/rl/checkpoint.h"

#include <cerrno>
#include <cstring>
#include <fstream>

#include "e2dc/rl/weights_file.h"
#include "e2dc/util/binary_io.h"
#include "e2dc/util/container_file.h"

namespace e2dc {
namespace rl {

namespace {
constexpr ContainerKind kCheckpoint{"E2DCCKPT", kCheckpointFormatVersion, "checkpoint"};
constexpr size_t kMaxExtra = size_t(1) << 30;
constexpr size_t kMaxCheckpointBytes = size_t(1) << 40;
constexpr size_t kMaxWeightsBytes = size_t(1) << 32;
}  // namespace

CheckpointParts captureCheckpoint(const Learner<float>& learner, const std::vector<char>& extra) {
  CheckpointParts p;
  p.weights = encodeWeights(learner.snapshot());
  ByteWriter head;
  head.putVector(p.weights);
  learner.save(head);
  p.head = std::move(head.bytes());
  ByteWriter tail;
  tail.putVector(extra);
  p.tail = std::move(tail.bytes());
  p.updates = learner.updates();
  return p;
}

bool writeCheckpointTemporary(const std::string& path, const CheckpointParts& parts,
                              const ReplayBuffer& replay, uint64_t* checksum, std::string* error) {
  ContainerStream out(kCheckpoint, path);
  std::string why;
  bool ok = out.open(&why);
  if (ok) {
    ByteWriter& w = out.payload();
    w.putBytes(parts.head);
    replay.save(w);
    w.putBytes(parts.tail);
    ok = out.finish(&why);
  }
  if (!ok) {
    if (error) *error = "checkpoint '" + path + "': " + why;
    return false;
  }
  if (checksum) *checksum = out.checksum();
  return true;
}

std::vector<char> encodeCheckpoint(const Learner<float>& learner, const ReplayBuffer& replay,
                                   const std::vector<char>& extra) {
  const CheckpointParts parts = captureCheckpoint(learner, extra);
  ByteWriter payload;
  payload.putBytes(parts.head);
  replay.save(payload);
  payload.putBytes(parts.tail);
  const std::vector<char>& p = payload.bytes();
  return encodeContainer(kCheckpoint, p.data(), p.size());
}

bool decodeCheckpoint(const char* data, size_t size, Learner<float>* learner, ReplayBuffer* replay,
                      std::vector<char>* extra, std::string* error) {
  const char* payload = nullptr;
  size_t have = 0;
  if (!decodeContainer(kCheckpoint, data, size, &payload, &have, error)) return false;
  auto fail = [&](const std::string& s) {
    if (error) *error = s;
    return false;
  };
  std::string why;
  // Validate every section first, then apply: a refused file changes nothing.
  for (bool validateOnly : {true, false}) {
    ByteReader r(payload, have);
    std::vector<char> weights;
    if (!r.getVector(&weights, kMaxWeightsBytes)) return fail("weights section is truncated");
    if (!learner->load(r, &why, validateOnly)) return fail(why);
    if (!replay->load(r, &why, validateOnly)) return fail(why);
    std::vector<char> x;
    if (!r.getVector(&x, kMaxExtra)) return fail("trainer section is truncated");
    if (r.remaining() != 0) return fail("corrupt: trailing bytes after the last section");
    if (!validateOnly && extra) *extra = std::move(x);
  }
  return true;
}

bool saveCheckpoint(const std::string& path, const Learner<float>& learner,
                    const ReplayBuffer& replay, const std::vector<char>& extra,
                    std::string* error) {
  std::string why;
  if (!writeCheckpointTemporary(path, captureCheckpoint(learner, extra), replay, nullptr, error))
    return false;
  if (!commitTemporary(path, &why) || !syncDirectoryOf(path, &why)) {
    if (error) *error = "checkpoint '" + path + "': " + why;
    return false;
  }
  return true;
}

bool loadCheckpoint(const std::string& path, Learner<float>* learner, ReplayBuffer* replay,
                    std::vector<char>* extra, std::string* error) {
  std::vector<char> file;
  std::string why;
  if (!readWholeFile(path, kMaxCheckpointBytes, &file, &why) ||
      !decodeCheckpoint(file.data(), file.size(), learner, replay, extra, &why)) {
    if (error) *error = "checkpoint '" + path + "': " + why;
    return false;
  }
  return true;
}

bool loadCheckpointWeights(const std::string& path, WeightSnapshot* snap, std::string* error) {
  auto fail = [&](const std::string& s) {
    if (error) *error = "checkpoint '" + path + "': " + s;
    return false;
  };
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(std::string("cannot open: ") + std::strerror(errno));
  // The container header, then the weights section's length; the embedded weights file carries
  // its own checksum, so the rest of the file need not be read.
  std::vector<char> head(kContainerHeaderBytes + sizeof(uint64_t));
  if (!in.read(head.data(), static_cast<std::streamsize>(head.size())))
    return fail("truncated: shorter than the header");
  if (std::memcmp(head.data(), kCheckpoint.magic, 8) != 0)
    return fail("not an e2dc checkpoint (bad magic)");
  uint32_t version = 0;
  std::memcpy(&version, head.data() + 8, sizeof version);
  if (version != kCheckpointFormatVersion)
    return fail("format version " + std::to_string(version) + ", this build reads version " +
                std::to_string(kCheckpointFormatVersion));
  uint64_t n = 0;
  std::memcpy(&n, head.data() + kContainerHeaderBytes, sizeof n);
  if (n > kMaxWeightsBytes) return fail("corrupt: implausible weights section size");
  // Allocate no more than the file holds: a corrupt size must not ask for gigabytes.
  in.seekg(0, std::ios::end);
  const uint64_t rest = static_cast<uint64_t>(in.tellg()) - head.size();
  in.seekg(static_cast<std::streamoff>(head.size()));
  if (!in || n > rest) return fail("truncated in the weights section");
  std::vector<char> weights(n);
  if (!in.read(weights.data(), static_cast<std::streamsize>(n)))
    return fail("truncated in the weights section");
  std::string why;
  if (!decodeWeights(weights.data(), weights.size(), snap, &why)) return fail(why);
  return true;
}

}  // namespace rl
}  // namespace e2dc
