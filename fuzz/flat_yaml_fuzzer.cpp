// libFuzzer target: parseFlatYaml on arbitrary text, then the strict conversions on every value.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "e2dc/util/flat_yaml.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<e2dc::KeyValue> kv;
  std::string error;
  if (!e2dc::parseFlatYaml(text, &kv, &error)) {
    if (error.empty()) {
      std::fprintf(stderr, "parseFlatYaml refused without a message\n");
      std::abort();
    }
    return 0;
  }
  for (const e2dc::KeyValue& p : kv) {
    // A key is never empty and never has a line break (the reader is line based).
    if (p.key.empty() || p.key.find('\n') != std::string::npos || p.line < 1) {
      std::fprintf(stderr, "parseFlatYaml gave a bad key '%s' at line %d\n", p.key.c_str(), p.line);
      std::abort();
    }
    long long i = 0;
    double d = 0;
    bool b = false;
    e2dc::parseInt(p.key, p.value, &i, &error);
    e2dc::parseDouble(p.key, p.value, &d, &error);
    e2dc::parseBool(p.key, p.value, &b, &error);
  }
  return 0;
}
