#include "e2dc/rl/signing.h"

namespace e2dc {
namespace rl {

namespace {
// The message-kind label (a transition's is train/transition.cpp's); a new encoding gets a new
// label, so old and new tags never match.
constexpr char kWeightsLabel[] = "e2dc weights v1";
}  // namespace

Tag signWeights(Hmac* mac, uint64_t runId, uint64_t version, const WeightSnapshot& snap) {
  mac->putString(kWeightsLabel, sizeof kWeightsLabel - 1);
  mac->putU64(runId).putU64(version).putU64(snap.layout.size());
  // rows and cols as the message's uint32 carries them, offsets as its uint64.
  for (const nn::TensorInfo& t : snap.layout) {
    mac->putString(t.name)
        .putU32(static_cast<uint32_t>(t.rows))
        .putU32(static_cast<uint32_t>(t.cols))
        .putU64(static_cast<uint64_t>(t.offset));
  }
  mac->putFloats(snap.data.data(), snap.data.size());
  return mac->finish();
}

Tag signWeights(const Key& key, uint64_t runId, uint64_t version, const WeightSnapshot& snap) {
  Hmac mac(key);
  return signWeights(&mac, runId, version, snap);
}

}  // namespace rl
}  // namespace e2dc
