#include "e2dc/rl/checkpoint.h"

#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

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

// --- the learner's section ---

namespace {
constexpr uint32_t kLearnerStateTag = 0x4c524e31;  // "LRN1"

void putParams(ByteWriter& w, const nn::ParamSet<float>& p) {
  w.putArray(p.value(), p.size());
}
template <class T>
void putAdam(ByteWriter& w, const nn::Adam<T>& a) {
  w.put<int64_t>(a.steps());
  w.putVector(a.m());
  w.putVector(a.v());
}

// The sizes the section records, in its order, with their setting names.
struct LearnerShape {
  static constexpr int kCount = 8;
  const char* names[kCount] = {"obs_dim",    "act_dim",       "hidden",           "embed_dim",
                               "batch_size", "num_quantiles", "target_quantiles", "target_actions"};
  int values[kCount];
  explicit LearnerShape(const LearnerConfig& c)
      : values{c.obsDim,          c.actDim,       c.hidden,
               c.embedDim,        c.batchSize,    isDistributional(c.variant) ? c.numQuantiles : 1,
               c.targetQuantiles, c.targetActions} {}
};
}  // namespace

void saveLearnerState(const Learner<float>& learner, ByteWriter& w) {
  const LearnerConfig& config = learner.config();
  w.put<uint32_t>(kLearnerStateTag);
  w.put<uint32_t>(sizeof(float));
  w.put<int32_t>(static_cast<int32_t>(config.variant));
  for (int v : LearnerShape(config).values) w.put<int32_t>(v);
  w.put<double>(config.gamma);  // what the critic's returns are discounted by
  w.put<int64_t>(learner.updates());
  w.put<double>(learner.logAlpha());
  putParams(w, learner.policy().params());
  putParams(w, learner.targetPolicy().params());
  for (int c = 0; c < 2; ++c) putParams(w, learner.critic(c).params());
  for (int c = 0; c < 2; ++c) putParams(w, learner.targetCritic(c).params());
  putAdam(w, learner.policyOptimizer());
  for (int c = 0; c < 2; ++c) putAdam(w, learner.criticOptimizer(c));
  putAdam(w, learner.alphaOptimizer());
  for (uint64_t s : learner.rng().state()) w.put<uint64_t>(s);
}

bool loadLearnerState(ByteReader& r, Learner<float>* learner, std::string* error,
                      bool validateOnly) {
  auto fail = [&](const std::string& s) {
    if (error) *error = s;
    return false;
  };
  const LearnerConfig& config = learner->config();
  uint32_t tag = 0, scalar = 0;
  int32_t variant = 0;
  if (!r.get(&tag) || tag != kLearnerStateTag) return fail("learner section missing or corrupt");
  if (!r.get(&scalar) || scalar != sizeof(float))
    return fail("learner state was saved with " + std::to_string(scalar) + "-byte scalars");
  if (!r.get(&variant) || variant != static_cast<int32_t>(config.variant))
    return fail("learner state is of variant " + variantName(static_cast<Variant>(variant)) +
                ", this learner is " + variantName(config.variant));
  const LearnerShape mine(config);
  for (int i = 0; i < LearnerShape::kCount; ++i) {
    int32_t v = 0;
    if (!r.get(&v)) return fail("learner section is truncated");
    if (v != mine.values[i]) {
      return fail(std::string("checkpoint has ") + mine.names[i] + " = " + std::to_string(v) +
                  ", this learner " + std::to_string(mine.values[i]));
    }
  }
  double gamma = 0;
  if (!r.get(&gamma)) return fail("learner section is truncated");
  if (gamma != config.gamma) {
    std::ostringstream s;
    s << "checkpoint has gamma = " << gamma << ", this learner " << config.gamma;
    return fail(s.str());
  }
  // Read everything into temporaries first: a failure leaves the learner untouched.
  int64_t updates = 0;
  double logAlpha = 0;
  if (!r.get(&updates) || !r.get(&logAlpha)) return fail("learner section is truncated");
  std::vector<AlignedVector<float>> params;
  std::vector<nn::ParamSet<float>*> sets = {
      &learner->policy().params(),        &learner->targetPolicy().params(),
      &learner->critic(0).params(),       &learner->critic(1).params(),
      &learner->targetCritic(0).params(), &learner->targetCritic(1).params()};
  for (auto* s : sets) {
    params.emplace_back(s->size());
    if (!r.getArray(params.back().data(), s->size()))
      return fail("network parameters are truncated or of the wrong size");
  }
  struct AdamState {
    int64_t t = 0;
    AlignedVector<float> m, v;
  };
  std::vector<AdamState> adam(3);
  nn::Adam<float>* opts[3] = {&learner->policyOptimizer(), &learner->criticOptimizer(0),
                              &learner->criticOptimizer(1)};
  for (int i = 0; i < 3; ++i) {
    if (!r.get(&adam[i].t) || !r.getVector(&adam[i].m, opts[i]->size()) ||
        !r.getVector(&adam[i].v, opts[i]->size()) || adam[i].m.size() != opts[i]->size() ||
        adam[i].v.size() != opts[i]->size())
      return fail("optimizer state is truncated or of the wrong size");
  }
  int64_t alphaT = 0;
  std::vector<double> alphaM, alphaV;
  if (!r.get(&alphaT) || !r.getVector(&alphaM, 1) || !r.getVector(&alphaV, 1) ||
      alphaM.size() != 1 || alphaV.size() != 1)
    return fail("temperature optimizer state is truncated");
  std::array<uint64_t, Rng::kStateWords> rs;
  for (auto& s : rs)
    if (!r.get(&s)) return fail("generator state is truncated");
  for (const auto& p : params)
    for (float v : p)
      if (!std::isfinite(v)) return fail("network parameters contain NaN/Inf");
  if (!std::isfinite(logAlpha)) return fail("log_alpha is not finite");
  if (validateOnly) return true;

  for (size_t i = 0; i < sets.size(); ++i)
    std::copy(params[i].begin(), params[i].end(), sets[i]->value());
  for (int i = 0; i < 3; ++i) {
    opts[i]->setSteps(adam[i].t);
    opts[i]->m() = adam[i].m;
    opts[i]->v() = adam[i].v;
  }
  nn::Adam<double>& alphaOpt = learner->alphaOptimizer();
  alphaOpt.setSteps(alphaT);
  alphaOpt.m().assign(alphaM.begin(), alphaM.end());
  alphaOpt.v().assign(alphaV.begin(), alphaV.end());
  learner->setUpdates(updates);
  learner->setLogAlpha(logAlpha);
  learner->rng().setState(rs);
  return true;
}

CheckpointParts captureCheckpoint(const Learner<float>& learner, const std::vector<char>& extra) {
  CheckpointParts p;
  p.weights = encodeWeights(learner.snapshot());
  ByteWriter head;
  head.putVector(p.weights);
  saveLearnerState(learner, head);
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
    if (!loadLearnerState(r, learner, &why, validateOnly)) return fail(why);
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
