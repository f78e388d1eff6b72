#include "e2dc/util/flat_yaml.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace e2dc {

static std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  const size_t b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

bool parseFlatYaml(const std::string& text, std::vector<KeyValue>* out, std::string* error) {
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    // A comment starts at a '#' at the line's start or after whitespace, unless the value is a
    // quoted string (then only after its closing quote).
    {
      size_t from = 0;
      const size_t colon = line.find(':');
      if (colon != std::string::npos) {
        const size_t v = line.find_first_not_of(" \t", colon + 1);
        if (v != std::string::npos && (line[v] == '"' || line[v] == '\'')) {
          const size_t close = line.find(line[v], v + 1);
          from = close == std::string::npos ? line.size() : close + 1;
        }
      }
      for (size_t i = from; i < line.size(); ++i) {
        if (line[i] == '#' && (i == 0 || line[i - 1] == ' ' || line[i - 1] == '\t')) {
          line.resize(i);
          break;
        }
      }
    }
    const std::string t = trim(line);
    if (t.empty() || t == "---") continue;
    if (line[0] == ' ' || line[0] == '\t') {
      if (error) *error = "line " + std::to_string(n) + ": nested values are not supported";
      return false;
    }
    const size_t colon = t.find(':');
    if (colon == std::string::npos || colon == 0) {
      if (error) *error = "line " + std::to_string(n) + ": expected 'key: value', got '" + t + "'";
      return false;
    }
    KeyValue kv;
    kv.key = trim(t.substr(0, colon));
    kv.value = trim(t.substr(colon + 1));
    if (kv.value.size() >= 2 && (kv.value.front() == '"' || kv.value.front() == '\'') &&
        kv.value.back() == kv.value.front())
      kv.value = kv.value.substr(1, kv.value.size() - 2);
    kv.line = n;
    out->push_back(kv);
  }
  return true;
}

bool readFlatYaml(const std::string& path, std::vector<KeyValue>* out, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    if (error) *error = "cannot read config '" + path + "'";
    return false;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  std::string why;
  if (!parseFlatYaml(ss.str(), out, &why)) {
    if (error) *error = path + ": " + why;
    return false;
  }
  return true;
}

bool parseInt(const std::string& key, const std::string& s, long long* out, std::string* error) {
  errno = 0;
  char* end = nullptr;
  // Accept 1e6-style integers too, as YAML files often write them.
  const double d = std::strtod(s.c_str(), &end);
  // |d| < 2^63 before the cast, which is undefined beyond it.
  if (s.empty() || *end != '\0' || errno != 0 || !(std::fabs(d) < 9.2e18) ||
      d != static_cast<double>(static_cast<long long>(d))) {
    if (error) *error = key + " = '" + s + "' is not an integer";
    return false;
  }
  *out = static_cast<long long>(d);
  return true;
}

bool parseDouble(const std::string& key, const std::string& s, double* out, std::string* error) {
  errno = 0;
  char* end = nullptr;
  const double d = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || errno != 0) {
    if (error) *error = key + " = '" + s + "' is not a number";
    return false;
  }
  *out = d;
  return true;
}

bool parseBool(const std::string& key, const std::string& s, bool* out, std::string* error) {
  if (s == "true" || s == "True" || s == "1")
    *out = true;
  else if (s == "false" || s == "False" || s == "0")
    *out = false;
  else {
    if (error) *error = key + " = '" + s + "' is not true/false";
    return false;
  }
  return true;
}

}  // namespace e2dc
