// Checks of a replay buffer's contents for tools and tests (e2dc_checkpoint_info, the chaos
// soak): how many transitions are held more than once.
#pragma once

#include <cstdint>

#include "e2dc/rl/replay_buffer.h"

namespace e2dc {
namespace rl {

// The transitions of the ring that equal an earlier one bit for bit (observation, action, reward,
// next observation, terminal): 0 when every transition is held once. A side list (a buffer being
// saved) is not looked at. O(n log n) time and 8n bytes of memory.
int64_t duplicateTransitions(const ReplayBuffer& replay);

}  // namespace rl
}  // namespace e2dc
