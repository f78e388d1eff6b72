#include "conversions.h"

#include <cmath>
#include <sstream>

namespace e2dc {
namespace nodes {

void snapshotToRequest(const rl::WeightSnapshot& snap, SetWeights::Request* req) {
  req->version = snap.version;
  const size_t n = snap.layout.size();
  req->names.resize(n);
  req->rows.resize(n);
  req->cols.resize(n);
  req->offsets.resize(n);
  for (size_t i = 0; i < n; ++i) {
    req->names[i] = snap.layout[i].name;
    req->rows[i] = static_cast<uint32_t>(snap.layout[i].rows);
    req->cols[i] = static_cast<uint32_t>(snap.layout[i].cols);
    req->offsets[i] = snap.layout[i].offset;
  }
  req->data = snap.data;
}

bool requestToSnapshot(const SetWeights::Request& req, rl::WeightSnapshot* snap,
                       std::string* error) {
  const size_t n = req.names.size();
  if (req.rows.size() != n || req.cols.size() != n || req.offsets.size() != n) {
    std::ostringstream s;
    s << "layout arrays disagree: " << n << " names, " << req.rows.size() << " rows, "
      << req.cols.size() << " cols, " << req.offsets.size() << " offsets";
    *error = s.str();
    return false;
  }
  snap->version = req.version;
  snap->layout.resize(n);
  for (size_t i = 0; i < n; ++i) {
    snap->layout[i].name = req.names[i];
    snap->layout[i].rows = static_cast<int>(req.rows[i]);
    snap->layout[i].cols = static_cast<int>(req.cols[i]);
    snap->layout[i].offset = static_cast<size_t>(req.offsets[i]);
  }
  snap->data = req.data;
  return true;
}

void decisionToSummary(const rl::Decision& d, QuantileSummary* msg) {
  msg->candidates = static_cast<uint32_t>(d.candidates);
  msg->action_dim = static_cast<uint32_t>(d.actDim);
  msg->summary_quantiles = static_cast<uint32_t>(d.quantiles);
  msg->chosen = static_cast<uint32_t>(d.chosen);
  msg->rule = rl::ruleName(d.rule);
  msg->lambda = static_cast<float>(d.lambda);
  msg->risk_level = static_cast<float>(d.riskLevel);
  const size_t L = static_cast<size_t>(d.candidates);
  msg->actions.assign(d.actions.begin(), d.actions.begin() + L * d.actDim);
  msg->mean.assign(d.mean.begin(), d.mean.begin() + L);
  msg->std.assign(d.stdDev.begin(), d.stdDev.begin() + L);
  msg->score.assign(d.score.begin(), d.score.begin() + L);
  if (d.quantiles > 0) {
    msg->fractions = d.fractions;
    msg->values.assign(d.values.begin(),
                       d.values.begin() + static_cast<size_t>(d.candidates) * d.quantiles);
  } else {
    msg->fractions.clear();
    msg->values.clear();
  }
}

}  // namespace nodes
}  // namespace e2dc
