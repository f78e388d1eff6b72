#include "e2dc/train/transition_ledger.h"

#include "e2dc/util/binary_io.h"

namespace e2dc {
namespace train {

namespace {
constexpr uint32_t kLedgerTag = 0x4744454c;  // "LEDG"
constexpr uint64_t kMaxAgents = 1 << 20;
constexpr size_t kMaxName = 4096;
}  // namespace

int64_t TransitionLedger::accepted(const std::string& agent, uint64_t seq) {
  int64_t lost = 0;
  if (!awaited_.empty()) {
    auto it = awaited_.find(agent);
    if (it != awaited_.end()) {
      if (seq > it->second) lost = static_cast<int64_t>(seq - it->second - 1);
      awaited_.erase(it);
    }
  }
  lost_ += lost;
  last_[agent] = seq;
  return lost;
}

void TransitionLedger::forget(const std::string& agent) {
  last_.erase(agent);
  awaited_.erase(agent);
}

std::vector<char> TransitionLedger::encode() const {
  ByteWriter w;
  w.put<uint32_t>(kLedgerTag);
  w.put<int64_t>(lost_);
  w.put<int64_t>(resumes_);
  // Agents not heard from since the last resume keep the seq the checkpoint had for them.
  std::map<std::string, uint64_t> all = awaited_;
  for (const auto& kv : last_) all[kv.first] = kv.second;
  w.put<uint64_t>(all.size());
  for (const auto& kv : all) {
    w.putString(kv.first);
    w.put<uint64_t>(kv.second);
  }
  return w.bytes();
}

bool TransitionLedger::resume(const std::vector<char>& block, std::string* error) {
  ByteReader r(block.data(), block.size());
  uint32_t tag = 0;
  if (!r.get(&tag) || tag != kLedgerTag) {
    ++resumes_;
    counted_ = false;
    return true;
  }
  int64_t lost = 0, resumes = 0;
  uint64_t n = 0;
  std::map<std::string, uint64_t> seqs;
  bool ok =
      r.get(&lost) && r.get(&resumes) && r.get(&n) && n <= kMaxAgents && lost >= 0 && resumes >= 0;
  for (uint64_t i = 0; ok && i < n; ++i) {
    std::string name;
    uint64_t seq = 0;
    ok = r.getString(&name, kMaxName) && r.get(&seq);
    if (ok) seqs[name] = seq;
  }
  if (!ok || r.remaining() != 0) {
    if (error) *error = "the checkpoint's transition ledger is corrupt";
    return false;
  }
  last_.clear();
  awaited_ = std::move(seqs);
  lost_ = lost;
  resumes_ = resumes + 1;
  counted_ = true;
  return true;
}

}  // namespace train
}  // namespace e2dc
