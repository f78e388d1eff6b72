// What a learner must remember across a crash to count the transitions the crash cost: the last
// seq accepted from each agent, kept in the checkpoint (learner_node's caller block, see
// learner_loop.h), with the totals of earlier restarts.
//
// After a resume, the first transition accepted from an agent of the checkpoint shows how many of
// its seqs the replay buffer lacks: the ones accepted after that save (gone with the learner),
// those in flight when it died and those sent while it was away. They are counted as lost, once
// per agent and resume. An agent whose seqs went backwards (it restarted too, numbering from 1)
// adds none: what it had sent is unknown. Agents renumber from the learner's count when it lists
// them (train/agent_loop.h), so a restarted agent alone loses nothing here.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace e2dc {
namespace train {

class TransitionLedger {
 public:
  // After every accepted transition of `agent`; returns how many of its transitions this one
  // shows lost in a restart (0 but for an awaited agent's first after a resume).
  int64_t accepted(const std::string& agent, uint64_t seq);
  // An agent the learner forgot (silent for agent_timeout): nothing more is expected of it.
  void forget(const std::string& agent);

  // The ledger as the checkpoint keeps it.
  std::vector<char> encode() const;
  // After a resume: the checkpoint's ledger, whose agents are then awaited; the resume is
  // counted. A block without the ledger's tag (empty: an older learner_node's checkpoint; or
  // e2dc_train's) holds none: nothing can be counted for this restart (counted() is false).
  // False with *error for a ledger that is corrupt, and the ledger is unchanged.
  bool resume(const std::vector<char>& block, std::string* error);
  // The last resume's checkpoint had a ledger (true before any resume).
  bool counted() const { return counted_; }

  int64_t lost() const { return lost_; }              // transitions lost in restarts, all resumes
  int64_t resumes() const { return resumes_; }        // times this run has been resumed
  size_t awaited() const { return awaited_.size(); }  // agents of the checkpoint not heard yet
  size_t agents() const { return last_.size(); }

 private:
  std::map<std::string, uint64_t> last_;     // the last seq accepted from each agent
  std::map<std::string, uint64_t> awaited_;  // the checkpoint's, for agents not heard since
  int64_t lost_ = 0, resumes_ = 0;
  bool counted_ = true;
};

}  // namespace train
}  // namespace e2dc
