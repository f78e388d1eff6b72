#include "e2dc/sim/mujoco_task.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace e2dc {
namespace sim {

MjModelPtr loadModel(const std::string& path, std::string* error) {
  char buf[1024] = {0};
  mjModel* m = mj_loadXML(path.c_str(), nullptr, buf, sizeof(buf));
  if (!m) {
    if (error) *error = "cannot load MJCF '" + path + "': " + buf;
    return nullptr;
  }
  return MjModelPtr(m);
}

TaskFactory mujocoFactory(
    std::function<std::unique_ptr<Task>(MjModelPtr model, std::string* error)> create) {
  return [create](const std::string& path, std::string* error) -> std::unique_ptr<Task> {
    MjModelPtr model = loadModel(path, error);
    if (!model) return nullptr;
    return create(std::move(model), error);
  };
}

MujocoTask::MujocoTask(MujocoSpec spec, MjModelPtr model, std::string* error)
    : spec_(std::move(spec)), model_(std::move(model)) {
  if (!model_) {
    if (error && error->empty()) *error = "no model";
    return;
  }
  std::ostringstream why;
  if (model_->nq != spec_.nq) why << " nq is " << model_->nq << ", expected " << spec_.nq << ";";
  if (model_->nv != spec_.nv) why << " nv is " << model_->nv << ", expected " << spec_.nv << ";";
  if (model_->nu != spec_.nu) why << " nu is " << model_->nu << ", expected " << spec_.nu << ";";
  if (!why.str().empty()) {
    if (error) *error = "model does not fit task '" + spec_.name + "':" + why.str();
    return;
  }
  spec_.actDim = spec_.nu;
  spec_.timestep = model_->opt.timestep;
  spec_.dt = spec_.timestep * spec_.frameSkip;
  data_.reset(mj_makeData(model_.get()));
  ctrl_.assign(spec_.nu, 0.0);
  ok_ = data_ != nullptr;
  if (!ok_ && error) *error = "mj_makeData failed for task '" + spec_.name + "'";
}

std::vector<std::pair<std::string, std::string>> MujocoTask::details() const {
  std::ostringstream timestep;
  timestep << spec_.timestep;
  return {{"engine", "mujoco"},
          {"nq", std::to_string(spec_.nq)},
          {"nv", std::to_string(spec_.nv)},
          {"nu", std::to_string(spec_.nu)},
          {"timestep", timestep.str()},
          {"frame_skip", std::to_string(spec_.frameSkip)}};
}

bool MujocoTask::fits(int rootJointType, int nbody, std::string* error) const {
  if (!ok_) return false;
  static const char* kTypeNames[] = {"free", "ball", "slide", "hinge"};
  const mjModel* m = model_.get();
  std::string why;
  if (rootJointType >= 0 && (m->njnt == 0 || m->jnt_type[0] != rootJointType)) {
    why = std::string("its first joint is not a ") + kTypeNames[rootJointType] + " joint";
  } else if (nbody > 0 && m->nbody != nbody) {
    why = "it has " + std::to_string(m->nbody) + " bodies, expected " + std::to_string(nbody);
  }
  if (why.empty()) return true;
  if (error) *error = "model does not fit task '" + spec_.name + "': " + why;
  return false;
}

void MujocoTask::reset(Rng& rng, double* obs) {
  mjData* d = data_.get();
  mj_resetData(model_.get(), d);
  applyResetNoise(rng);
  mj_forward(model_.get(), d);
  episodeStep_ = 0;
  observe(obs);
}

static int warningCount(const mjData* d) {
  // The warnings that mean the integration went wrong; MuJoCo resets the state after them.
  return d->warning[mjWARN_BADQACC].number + d->warning[mjWARN_BADQPOS].number +
         d->warning[mjWARN_BADQVEL].number + d->warning[mjWARN_BADCTRL].number;
}

bool MujocoTask::step(const double* action, int actDim, double* obs, StepResult* result,
                      std::string* error) {
  if (!checkAction(spec_, action, actDim, error)) return false;
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  for (int i = 0; i < spec_.nu; ++i) {
    const double a = std::clamp(action[i], -1.0, 1.0);
    if (m->actuator_ctrllimited[i]) {
      const double lo = m->actuator_ctrlrange[2 * i], hi = m->actuator_ctrlrange[2 * i + 1];
      ctrl_[i] = lo + 0.5 * (a + 1.0) * (hi - lo);
    } else {
      ctrl_[i] = a;
    }
    d->ctrl[i] = ctrl_[i];
  }
  *result = StepResult();
  const int warningsBefore = warningCount(d);
  beforeStep();
  for (int k = 0; k < spec_.frameSkip; ++k) mj_step(m, d);
  mj_rnePostConstraint(m, d);
  ++episodeStep_;

  bool finite = true;
  for (int i = 0; i < m->nq && finite; ++i) finite = std::isfinite(d->qpos[i]);
  for (int i = 0; i < m->nv && finite; ++i) finite = std::isfinite(d->qvel[i]);
  const bool warned = warningCount(d) != warningsBefore;
  if (finite && !warned) {
    evaluate(ctrl_.data(), result);
    observe(obs);
    for (int i = 0; i < spec_.obsDim && finite; ++i) finite = std::isfinite(obs[i]);
  }
  if (!finite || warned) {
    // A diverged simulation ends the episode as a failure; nothing non-finite leaves the task.
    *result = StepResult();
    result->terminated = true;
    result->diverged = true;
    result->warning = warned ? "MuJoCo reported an unstable simulation (bad qacc/qpos/qvel) at t=" +
                                   std::to_string(d->time)
                             : "simulation state became non-finite at t=" + std::to_string(d->time);
    mj_resetData(m, d);
    mj_forward(m, d);
    observe(obs);
    return true;
  }
  result->reward = 0.0;
  for (size_t i = 0; i < spec_.rewardTerms.size(); ++i) result->reward += result->terms[i];
  if (!result->terminated && episodeStep_ >= spec_.maxSteps) result->truncated = true;
  return true;
}

void MujocoTask::rootPose(double pos[3], double quat[4]) const {
  const mjData* d = data_.get();
  const int b = std::min(rootBody_, model_->nbody - 1);
  for (int i = 0; i < 3; ++i) pos[i] = d->xpos[3 * b + i];
  for (int i = 0; i < 4; ++i) quat[i] = d->xquat[4 * b + i];
}

namespace {

// The colour mjv_updateScene gives a geom: its material's when the geom keeps the default rgba.
void geomColour(const mjModel* m, int g, float rgba[4]) {
  const float* own = m->geom_rgba + 4 * g;
  const int mat = m->geom_matid[g];
  const bool isDefault = own[0] == 0.5f && own[1] == 0.5f && own[2] == 0.5f && own[3] == 1.0f;
  const float* c = (mat >= 0 && isDefault) ? m->mat_rgba + 4 * mat : own;
  for (int i = 0; i < 4; ++i) rgba[i] = c[i];
}

bool shapeKind(int geomType, ShapeKind* kind) {
  switch (geomType) {
    case mjGEOM_PLANE:
      *kind = ShapeKind::kPlane;
      return true;
    case mjGEOM_SPHERE:
      *kind = ShapeKind::kSphere;
      return true;
    case mjGEOM_CAPSULE:
      *kind = ShapeKind::kCapsule;
      return true;
    case mjGEOM_ELLIPSOID:
      *kind = ShapeKind::kEllipsoid;
      return true;
    case mjGEOM_CYLINDER:
      *kind = ShapeKind::kCylinder;
      return true;
    case mjGEOM_BOX:
      *kind = ShapeKind::kBox;
      return true;
    case mjGEOM_MESH:
      *kind = ShapeKind::kMesh;
      return true;
    default:
      return false;  // height fields are not drawn
  }
}

std::string objectName(const mjModel* m, int type, int id, const std::string& fallback) {
  const char* name = mj_id2name(m, type, id);
  return name && *name ? std::string(name) : fallback;
}

}  // namespace

void MujocoTask::sceneLayout(SceneLayout* layout) const {
  const mjModel* m = model_.get();
  layout->bodies.clear();
  layout->shapes.clear();
  for (int b = 1; b < m->nbody; ++b)
    layout->bodies.push_back(objectName(m, mjOBJ_BODY, b, "body" + std::to_string(b)));
  std::vector<int> perBody(m->nbody, 0);
  for (int g = 0; g < m->ngeom; ++g) {
    ShapeKind kind;
    float rgba[4];
    geomColour(m, g, rgba);
    if (m->geom_group[g] > 2 || rgba[3] <= 0.0f || !shapeKind(m->geom_type[g], &kind)) continue;
    const int body = m->geom_bodyid[g];
    SceneShape s;
    const std::string owner = body == 0 ? "world" : layout->bodies[body - 1];
    s.name = objectName(m, mjOBJ_GEOM, g, owner + "_" + std::to_string(perBody[body]));
    ++perBody[body];
    s.body = body - 1;
    s.kind = kind;
    for (int i = 0; i < 3; ++i) s.size[i] = m->geom_size[3 * g + i];
    for (int i = 0; i < 3; ++i) s.local.pos[i] = m->geom_pos[3 * g + i];
    for (int i = 0; i < 4; ++i) s.local.quat[i] = m->geom_quat[4 * g + i];
    for (int i = 0; i < 4; ++i) s.rgba[i] = rgba[i];
    if (kind == ShapeKind::kMesh) {
      const int mesh = m->geom_dataid[g];
      const float* vert = m->mesh_vert + 3 * m->mesh_vertadr[mesh];
      const int* face = m->mesh_face + 3 * m->mesh_faceadr[mesh];
      s.vertices.reserve(9 * m->mesh_facenum[mesh]);
      for (int f = 0; f < m->mesh_facenum[mesh]; ++f)
        for (int c = 0; c < 3; ++c)
          for (int i = 0; i < 3; ++i) s.vertices.push_back(vert[3 * face[3 * f + c] + i]);
    }
    layout->shapes.push_back(std::move(s));
  }
}

void MujocoTask::bodyPoses(std::vector<Pose>* poses) const {
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  poses->resize(m->nbody - 1);
  for (int b = 1; b < m->nbody; ++b) {
    Pose& p = (*poses)[b - 1];
    for (int i = 0; i < 3; ++i) p.pos[i] = d->xpos[3 * b + i];
    for (int i = 0; i < 4; ++i) p.quat[i] = d->xquat[4 * b + i];
  }
}

std::vector<double> MujocoTask::getState() const {
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  std::vector<double> s;
  s.reserve(3 + m->nq + 2 * m->nv + m->na + m->nu);
  s.push_back(d->time);
  s.insert(s.end(), d->qpos, d->qpos + m->nq);
  s.insert(s.end(), d->qvel, d->qvel + m->nv);
  s.insert(s.end(), d->act, d->act + m->na);
  s.insert(s.end(), d->qacc_warmstart, d->qacc_warmstart + m->nv);
  s.insert(s.end(), d->ctrl, d->ctrl + m->nu);
  s.push_back(static_cast<double>(episodeStep_));
  s.push_back(stepAnchor());
  return s;
}

bool MujocoTask::setState(const std::vector<double>& s, std::string* error) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  const size_t want = 3 + m->nq + 2 * m->nv + m->na + m->nu;
  if (s.size() != want) {
    if (error) {
      *error = "task state has " + std::to_string(s.size()) + " values, task '" + spec_.name +
               "' needs " + std::to_string(want);
    }
    return false;
  }
  for (size_t i = 0; i < s.size(); ++i) {
    if (!std::isfinite(s[i])) {
      if (error) *error = "task state value " + std::to_string(i) + " is not finite";
      return false;
    }
  }
  const double* p = s.data();
  d->time = *p++;
  std::copy(p, p + m->nq, d->qpos), p += m->nq;
  std::copy(p, p + m->nv, d->qvel), p += m->nv;
  std::copy(p, p + m->na, d->act), p += m->na;
  std::vector<double> warm(p, p + m->nv);
  p += m->nv;
  std::copy(p, p + m->nu, d->ctrl), p += m->nu;
  episodeStep_ = static_cast<int>(*p++);
  const double anchor = *p;
  mj_forward(m, d);
  mj_rnePostConstraint(m, d);
  // mj_forward may renormalise free-joint quaternions in qpos by an ulp: put back the saved bits,
  // which the next mj_step starts from, and the warm start it overwrote.
  std::copy(s.data() + 1, s.data() + 1 + m->nq, d->qpos);
  std::copy(warm.begin(), warm.end(), d->qacc_warmstart);
  restoreStepAnchor(anchor);
  return true;
}

}  // namespace sim
}  // namespace e2dc
