// The one check for arrays and scalars that arrive from outside (messages, files, callers):
// "" when they are right, else a message naming `what`, the size or the first bad index.
#pragma once

#include <cstddef>
#include <string>

namespace e2dc {

std::string checkValues(const char* what, const float* v, size_t n, size_t expected);
std::string checkFinite(const char* what, double x);

}  // namespace e2dc
