#include "params.h"

#include <ros/param.h>

#include "e2dc/util/key_file.h"

namespace e2dc {
namespace nodes {

namespace {

train::SettingValue toValue(XmlRpc::XmlRpcValue& v) {
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return train::SettingValue::ofBool(static_cast<bool>(v));
    case XmlRpc::XmlRpcValue::TypeInt:
      return train::SettingValue::ofInt(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble:
      return train::SettingValue::ofDouble(static_cast<double>(v));
    case XmlRpc::XmlRpcValue::TypeString:
      return train::SettingValue::ofText(static_cast<std::string>(v));
    default:
      return train::SettingValue::ofText(v.toXml());  // a list or struct: refused by its text
  }
}

}  // namespace

bool loadSettings(const ros::NodeHandle& pnh, unsigned program, train::Settings* out,
                  std::string* error) {
  std::vector<std::string> names;
  if (!ros::param::getParamNames(names)) {
    *error = "cannot list the parameters on the parameter server";
    return false;
  }
  const std::string prefix = pnh.getNamespace() + "/";
  train::SettingsBuilder builder(program);
  for (const std::string& full : names) {
    if (full.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string key = full.substr(prefix.size());
    if (key.find('/') != std::string::npos) continue;  // a nested namespace, not ours
    XmlRpc::XmlRpcValue v;
    if (!pnh.getParam(key, v)) continue;
    if (!train::isSettingKey(key) && !train::isRenamedKey(key)) {  // a renamed one is refused
      ROS_WARN("%s: unknown parameter (not a setting of any e2dc program; ignored)", full.c_str());
      continue;
    }
    if (!builder.add(key, toValue(v), full, error)) return false;
  }
  *out = builder.build();
  train::Settings& s = *out;
  if (!train::resolveTaskSizes(s.task, &s.learner.obsDim, &s.learner.actDim, error)) {
    *error = "settings under " + pnh.getNamespace() + ": " + *error;
    return false;
  }
  std::string why;
  if (!train::validate(s, program, &why)) {
    *error = "settings under " + pnh.getNamespace() + ": " + why;
    return false;
  }
  return true;
}

bool loadKey(const train::Settings& settings, const std::string& node, Key* key, bool* have,
             std::string* error) {
  *have = false;
  if (settings.keyFile.empty()) {
    ROS_WARN(
        "%s: no key_file: weights and transitions are NOT authenticated; anyone on the ROS "
        "graph can push weights and feed transitions (see docs/security.md)",
        node.c_str());
    return true;
  }
  std::string path;
  if (!resolveKeyFile(settings.keyFile, &path, error) ||
      !loadOrCreateKey(path, /*create=*/true, key, error))
    return false;
  *have = true;
  return true;
}

std::vector<std::string> splitNames(const std::string& s) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s + " ") {
    if (c == ' ' || c == ',' || c == '\t') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  return out;
}

}  // namespace nodes
}  // namespace e2dc
