#include "e2dc/rl/weight_snapshot.h"

#include <cmath>

namespace e2dc {
namespace rl {

template <class T>
void appendToSnapshot(const std::string& prefix, const nn::ParamSet<T>& params,
                      WeightSnapshot* snap) {
  const size_t base = snap->data.size();
  for (nn::TensorInfo t : params.layout()) {
    t.name = prefix + t.name;
    t.offset += base;
    snap->layout.push_back(t);
  }
  const T* v = params.value();
  for (size_t i = 0; i < params.size(); ++i) snap->data.push_back(static_cast<float>(v[i]));
}

template void appendToSnapshot<float>(const std::string&, const nn::ParamSet<float>&,
                                      WeightSnapshot*);
template void appendToSnapshot<double>(const std::string&, const nn::ParamSet<double>&,
                                       WeightSnapshot*);

bool checkSnapshot(const WeightSnapshot& snap, const std::vector<nn::TensorInfo>& expected,
                   std::string* error) {
  auto fail = [&](const std::string& s) {
    if (error) *error = s;
    return false;
  };
  if (snap.layout.size() != expected.size()) {
    return fail("weights have " + std::to_string(snap.layout.size()) + " tensors, expected " +
                std::to_string(expected.size()));
  }
  size_t total = 0;
  for (size_t i = 0; i < expected.size(); ++i) {
    const nn::TensorInfo& a = snap.layout[i];
    const nn::TensorInfo& e = expected[i];
    if (a.name != e.name)
      return fail("tensor " + std::to_string(i) + " is '" + a.name + "', expected '" + e.name +
                  "'");
    if (a.rows != e.rows || a.cols != e.cols) {
      return fail("tensor '" + a.name + "' is " + std::to_string(a.rows) + "x" +
                  std::to_string(a.cols) + ", expected " + std::to_string(e.rows) + "x" +
                  std::to_string(e.cols));
    }
    if (a.offset != e.offset) {
      return fail("tensor '" + a.name + "' starts at " + std::to_string(a.offset) + ", expected " +
                  std::to_string(e.offset));
    }
    total += e.size();
  }
  if (snap.data.size() != total) {
    return fail("weights have " + std::to_string(snap.data.size()) + " values, layout needs " +
                std::to_string(total));
  }
  for (size_t i = 0; i < snap.data.size(); ++i) {
    if (!std::isfinite(snap.data[i])) {
      std::string name = "?";
      for (const auto& t : expected)
        if (i >= t.offset && i < t.offset + t.size()) name = t.name;
      return fail("weight " + std::to_string(i) + " (in '" + name + "') is not finite");
    }
  }
  return true;
}

}  // namespace rl
}  // namespace e2dc
