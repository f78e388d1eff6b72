// What a tool was built from: "commit: SHA[-dirty]" and the build's type, compiler and flags, one
// "key: value" per line (generated at build time by cmake/build_info.cmake).
#pragma once

namespace e2dc {
const char* buildInfo();
}  // namespace e2dc
