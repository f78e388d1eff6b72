// An enum's values with their names, as settings files, flags and messages spell them: one table
// per enum, which its parse and name functions and the settings table (train/settings.cpp) read,
// so a name is written once and nothing depends on the order of the enum's values.
#pragma once

#include <string>
#include <vector>

namespace e2dc {

struct EnumName {
  int value;  // static_cast<int> of the enum value
  const char* name;
};
// In the order messages list them.
using EnumNames = std::vector<EnumName>;

// The value called `name`; false (and *value untouched) when no entry has that name.
inline bool parseEnumName(const EnumNames& names, const std::string& name, int* value) {
  for (const EnumName& n : names) {
    if (name == n.name) {
      *value = n.value;
      return true;
    }
  }
  return false;
}

// The name of `value`; "?" for a value the table lacks.
inline const char* enumNameOf(const EnumNames& names, int value) {
  for (const EnumName& n : names)
    if (n.value == value) return n.name;
  return "?";
}

// Every name, separated by " | ".
inline std::string enumNamesText(const EnumNames& names) {
  std::string out;
  for (const EnumName& n : names) out += (out.empty() ? "" : " | ") + std::string(n.name);
  return out;
}

}  // namespace e2dc
