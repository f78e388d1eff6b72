// The core's health report (train/health.h) as a diagnostic_updater status: the level, the
// message and the key/value pairs, unchanged. The nodes decide nothing about health themselves.
#pragma once

#include <diagnostic_updater/DiagnosticStatusWrapper.h>

#include "e2dc/train/health.h"

namespace e2dc {
namespace nodes {

inline void fillStatus(const train::Health& h, diagnostic_updater::DiagnosticStatusWrapper& s) {
  s.summary(static_cast<unsigned char>(h.level), h.message);
  for (const auto& kv : h.values) s.add(kv.first, kv.second);
}

}  // namespace nodes
}  // namespace e2dc
