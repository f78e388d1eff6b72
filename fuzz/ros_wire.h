// A walk over a ROS 1 serialized message that checks every array and string length against the
// bytes left, before ros::serialization sees it: roscpp resizes a vector to the length it reads
// and only then finds the stream too short, so a 4-byte length of 0xffffffff would make the
// fuzzer allocate 16 GB instead of testing our code. Inputs this refuses, ROS refuses too.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace e2dc {
namespace fuzz {

// layout: one character per field, in order: 'b' 1 byte, 'i' 4 bytes, 'q' 8 bytes, 's' string,
// 'S' string[], 'I' 4-byte array (uint32[], float32[]), 'Q' 8-byte array.
inline bool lengthsFit(const uint8_t* p, size_t size, const char* layout) {
  size_t at = 0;
  auto length = [&](uint32_t* n) {
    if (size - at < 4) return false;
    std::memcpy(n, p + at, 4);
    at += 4;
    return true;
  };
  auto skip = [&](uint64_t bytes) {
    if (bytes > size - at) return false;
    at += static_cast<size_t>(bytes);
    return true;
  };
  for (const char* f = layout; *f; ++f) {
    uint32_t n = 0;
    switch (*f) {
      case 'b':
        if (!skip(1)) return false;
        break;
      case 'i':
        if (!skip(4)) return false;
        break;
      case 'q':
        if (!skip(8)) return false;
        break;
      case 's':
        if (!length(&n) || !skip(n)) return false;
        break;
      case 'S':
        if (!length(&n)) return false;
        for (uint32_t k = 0; k < n; ++k) {
          uint32_t m = 0;
          if (!length(&m) || !skip(m)) return false;
        }
        break;
      case 'I':
        if (!length(&n) || !skip(uint64_t(n) * 4)) return false;
        break;
      case 'Q':
        if (!length(&n) || !skip(uint64_t(n) * 8)) return false;
        break;
      default:
        return false;
    }
  }
  return true;
}

}  // namespace fuzz
}  // namespace e2dc
