#include "params.h"

#include <iomanip>
#include <sstream>

#include "e2dc/rl/options.h"
#include "e2dc/sim/task.h"
#include "e2dc/util/flat_yaml.h"

namespace e2dc {
namespace nodes {

bool paramText(const ros::NodeHandle& pnh, const std::string& key, std::string* out) {
  XmlRpc::XmlRpcValue v;
  if (!pnh.getParam(key, v)) return false;
  std::ostringstream s;
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      s << (static_cast<bool>(v) ? "true" : "false");
      break;
    case XmlRpc::XmlRpcValue::TypeInt:
      s << static_cast<int>(v);
      break;
    case XmlRpc::XmlRpcValue::TypeDouble:
      s << std::setprecision(17) << static_cast<double>(v);
      break;
    case XmlRpc::XmlRpcValue::TypeString:
      s << static_cast<std::string>(v);
      break;
    default:
      s << v.toXml();  // a list or struct: let the parser refuse it with its text
      break;
  }
  *out = s.str();
  return true;
}

bool loadRlConfig(const ros::NodeHandle& pnh, int obsDim, int actDim, rl::LearnerConfig* learner,
                  rl::ActorConfig* actor, std::string* error) {
  std::string v, why;
  if (paramText(pnh, "variant", &v) && !rl::setOption("variant", v, learner, actor, &why)) {
    *error = pnh.resolveName("variant") + ": " + why;
    return false;
  }
  for (const auto& kv : rl::listOptions(*learner, *actor)) {
    if (kv.first == "variant" || !paramText(pnh, kv.first, &v)) continue;
    if (!rl::setOption(kv.first, v, learner, actor, &why)) {
      *error = pnh.resolveName(kv.first) + ": " + why;
      return false;
    }
  }
  learner->obsDim = obsDim;
  learner->actDim = actDim;
  if (!rl::validate(*learner, &why) || !rl::validate(*actor, &why)) {
    *error = "configuration under " + pnh.getNamespace() + ": " + why;
    return false;
  }
  if (actor->ucb && !rl::isDistributional(learner->variant)) {
    *error = pnh.resolveName("ucb") + ": UCB needs a quantile critic, variant " +
             rl::variantName(learner->variant) + " has none";
    return false;
  }
  return true;
}

std::string taskName(const ros::NodeHandle& pnh) {
  std::string task;
  if (paramText(pnh, "task", &task) && !task.empty()) return task;
  std::string model = getString(pnh, "model", "");
  if (model.empty()) return "cartpole";
  const size_t slash = model.find_last_of('/');
  if (slash != std::string::npos) model = model.substr(slash + 1);
  if (model.size() > 4 && model.compare(model.size() - 4, 4, ".xml") == 0)
    model.resize(model.size() - 4);
  return model;
}

bool loadDims(const ros::NodeHandle& pnh, int* obsDim, int* actDim, std::string* error) {
  int64_t o = 0, a = 0;
  if (!getInt(pnh, "obs_dim", 0, 0, 1 << 20, &o, error)) return false;
  if (!getInt(pnh, "act_dim", 0, 0, 1 << 20, &a, error)) return false;
  if (o > 0 && a > 0) {
    *obsDim = static_cast<int>(o);
    *actDim = static_cast<int>(a);
    return true;
  }
  const std::string task = taskName(pnh);
  std::string why;
  auto t = sim::makeTask(task, getString(pnh, "model", ""), &why);
  if (!t) {
    *error = pnh.resolveName("task") + " = '" + task + "': " + why +
             " (set obs_dim and act_dim for a simulator outside the core)";
    return false;
  }
  *obsDim = o > 0 ? static_cast<int>(o) : t->spec().obsDim;
  *actDim = a > 0 ? static_cast<int>(a) : t->spec().actDim;
  return true;
}

bool getInt(const ros::NodeHandle& pnh, const std::string& key, int64_t def, int64_t lo, int64_t hi,
            int64_t* out, std::string* error) {
  std::string text;
  long long v = def;
  if (paramText(pnh, key, &text)) {
    std::string why;
    double d;
    // Accept 1e6 or 1000000.0 from YAML as long as the value is integral.
    if (!parseInt(key, text, &v, &why)) {
      if (!parseDouble(key, text, &d, &why) ||
          d != static_cast<double>(static_cast<long long>(d))) {
        *error = pnh.resolveName(key) + " = '" + text + "' is not an integer";
        return false;
      }
      v = static_cast<long long>(d);
    }
  }
  if (v < lo || v > hi) {
    *error = pnh.resolveName(key) + " = " + std::to_string(v) + " is outside [" +
             std::to_string(lo) + ", " + std::to_string(hi) + "]";
    return false;
  }
  *out = v;
  return true;
}

bool getDouble(const ros::NodeHandle& pnh, const std::string& key, double def, double lo, double hi,
               double* out, std::string* error) {
  std::string text, why;
  double v = def;
  if (paramText(pnh, key, &text) && !parseDouble(key, text, &v, &why)) {
    *error = pnh.resolveName(key) + " = '" + text + "' is not a number";
    return false;
  }
  if (!(v >= lo && v <= hi)) {
    std::ostringstream s;
    s << pnh.resolveName(key) << " = " << v << " is outside [" << lo << ", " << hi << "]";
    *error = s.str();
    return false;
  }
  *out = v;
  return true;
}

bool getBool(const ros::NodeHandle& pnh, const std::string& key, bool def, bool* out,
             std::string* error) {
  std::string text, why;
  bool v = def;
  if (paramText(pnh, key, &text) && !parseBool(key, text, &v, &why)) {
    *error = pnh.resolveName(key) + " = '" + text + "' is not true or false";
    return false;
  }
  *out = v;
  return true;
}

std::string getString(const ros::NodeHandle& pnh, const std::string& key, const std::string& def) {
  std::string text;
  return paramText(pnh, key, &text) ? text : def;
}

std::vector<std::string> getStringList(const ros::NodeHandle& pnh, const std::string& key) {
  std::vector<std::string> out;
  XmlRpc::XmlRpcValue v;
  if (!pnh.getParam(key, v)) return out;
  if (v.getType() == XmlRpc::XmlRpcValue::TypeArray) {
    for (int i = 0; i < v.size(); ++i)
      if (v[i].getType() == XmlRpc::XmlRpcValue::TypeString) out.push_back(v[i]);
    return out;
  }
  if (v.getType() != XmlRpc::XmlRpcValue::TypeString) return out;
  std::string s = v, cur;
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
