// Buffers that Eigen reads are allocated at Eigen's widest alignment (64 bytes with AVX-512).
// Eigen peels unaligned heads off its vectorised loops, so the summation order - and the last bits
// of a result - would otherwise depend on where malloc happened to put a buffer; aligned buffers
// make two runs with the same seed bit-identical.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace e2dc {

template <class T>
using AlignedVector = std::vector<T, Eigen::aligned_allocator<T>>;

}  // namespace e2dc
