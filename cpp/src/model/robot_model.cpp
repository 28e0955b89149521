// RobotModel — URDF → pinocchio::Model with a free-flyer root, armature and
// contact frames from RobotModelOptions. Construction-time only (allocates,
// throws); nothing here runs in the control loop.
#include "poise/model/robot_model.hpp"

#include <cassert>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <pinocchio/parsers/urdf.hpp>

namespace poise {

namespace {

std::string joinNames(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i) out += ", ";
    out += names[i];
  }
  return out.empty() ? std::string("(none)") : out;
}

}  // namespace

RobotModel::RobotModel() : model_(std::make_unique<pinocchio::Model>()) {}
RobotModel::RobotModel(RobotModel&&) noexcept = default;
RobotModel& RobotModel::operator=(RobotModel&&) noexcept = default;
RobotModel::~RobotModel() = default;

RobotModel RobotModel::fromUrdf(const std::string& urdf_xml, const RobotModelOptions& options) {
  RobotModel rm;
  pinocchio::Model& model = *rm.model_;

  // --- parse --------------------------------------------------------------
  if (urdf_xml.find("<robot") == std::string::npos)
    throw std::invalid_argument("RobotModel.fromUrdf(urdf_xml): not a URDF document (no <robot> element)");
  try {
    pinocchio::urdf::buildModelFromXML(urdf_xml, pinocchio::JointModelFreeFlyer(), model);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("RobotModel.fromUrdf(urdf_xml): cannot parse the URDF: ") + e.what());
  }
  if (model.njoints < 3)
    throw std::invalid_argument(
        "RobotModel.fromUrdf(urdf_xml): the URDF has no actuated joint (only the free-flyer root)");

  // --- joints (1-DoF, configuration order == velocity order) ---------------
  const int nj = model.nv - 6;
  rm.joint_names_.reserve(static_cast<std::size_t>(nj));
  for (pinocchio::JointIndex j = 2; j < static_cast<pinocchio::JointIndex>(model.njoints); ++j) {
    const auto& jm = model.joints[j];
    if (jm.nq() != 1 || jm.nv() != 1)
      throw std::invalid_argument("RobotModel.fromUrdf(urdf_xml): joint '" + model.names[j] + "' has nq = " +
                                  std::to_string(jm.nq()) + ", nv = " + std::to_string(jm.nv()) +
                                  "; only 1-DoF revolute/prismatic joints are supported (use 'revolute' with "
                                  "limits instead of 'continuous')");
    if (jm.idx_q() != jm.idx_v() + 1)
      throw std::invalid_argument("RobotModel.fromUrdf(urdf_xml): joint '" + model.names[j] +
                                  "': configuration and velocity indices are not aligned");
    rm.joint_names_.push_back(model.names[j]);
  }
  assert(model.nq == model.nv + 1 && model.joints[1].nv() == 6);

  rm.q_lower_ = model.lowerPositionLimit.tail(nj);
  rm.q_upper_ = model.upperPositionLimit.tail(nj);
  rm.v_limit_ = model.upperVelocityLimit.tail(nj);
  rm.effort_limit_ = model.upperEffortLimit.tail(nj);

  // --- armature -------------------------------------------------------------
  model.armature.setZero(model.nv);
  std::vector<bool> seen(static_cast<std::size_t>(nj), false);
  for (const auto& [name, value] : options.armature) {
    const std::string field = "RobotModelOptions.armature['" + name + "']";
    int idx = -1;
    for (int i = 0; i < nj; ++i)
      if (rm.joint_names_[static_cast<std::size_t>(i)] == name) idx = i;
    if (idx < 0)
      throw std::invalid_argument(field + ": no such joint; joints are: " + joinNames(rm.joint_names_));
    if (!std::isfinite(value) || value < 0.0) {
      std::ostringstream os;
      os << field << ": armature must be finite and >= 0 [kg·m²], got " << value;
      throw std::invalid_argument(os.str());
    }
    if (seen[static_cast<std::size_t>(idx)])
      throw std::invalid_argument(field + ": joint given twice");
    seen[static_cast<std::size_t>(idx)] = true;
    model.armature[6 + idx] = value;
  }
  rm.armature_ = model.armature.tail(nj);

  // --- contact frames --------------------------------------------------------
  for (const auto& name : options.contact_frames) {
    if (!model.existFrame(name)) {
      std::vector<std::string> frames;
      for (const auto& f : model.frames)
        if (f.type == pinocchio::BODY || f.type == pinocchio::FIXED_JOINT || f.type == pinocchio::OP_FRAME)
          frames.push_back(f.name);
      throw std::invalid_argument("RobotModelOptions.contact_frames['" + name +
                                  "']: no such frame in the URDF; link/fixed-joint frames are: " +
                                  joinNames(frames));
    }
    for (const auto& other : rm.contact_frames_)
      if (other == name)
        throw std::invalid_argument("RobotModelOptions.contact_frames['" + name + "']: frame given twice");
    rm.contact_frames_.push_back(name);
    rm.contact_frame_ids_.push_back(static_cast<std::size_t>(model.getFrameId(name)));
  }

  // --- mass -------------------------------------------------------------------
  double m = 0.0;
  for (const auto& I : model.inertias) m += I.mass();
  if (!(m > 0.0))
    throw std::invalid_argument("RobotModel.fromUrdf(urdf_xml): total mass must be > 0 (got " +
                                std::to_string(m) + " kg); give the links <inertial> elements");
  rm.mass_ = m;
  return rm;
}

int RobotModel::nq() const { return model_->nq; }
int RobotModel::nv() const { return model_->nv; }

int RobotModel::jointIndex(const std::string& name) const {
  for (std::size_t i = 0; i < joint_names_.size(); ++i)
    if (joint_names_[i] == name) return static_cast<int>(i);
  throw std::invalid_argument("RobotModel.jointIndex('" + name + "'): no such joint; joints are: " +
                              joinNames(joint_names_));
}

std::size_t RobotModel::frameId(const std::string& name) const {
  if (!model_->existFrame(name))
    throw std::invalid_argument("RobotModel.frameId('" + name + "'): no such frame");
  return static_cast<std::size_t>(model_->getFrameId(name));
}

int RobotModel::numFrames() const { return model_->nframes; }

const std::string& RobotModel::frameName(std::size_t frame_id) const {
  if (frame_id >= model_->frames.size())
    throw std::out_of_range("RobotModel.frameName(" + std::to_string(frame_id) + "): frame ids are 0.." +
                            std::to_string(model_->frames.size() - 1));
  return model_->frames[frame_id].name;
}

VecX RobotModel::neutralConfiguration() const {
  VecX q = VecX::Zero(model_->nq);
  q[6] = 1.0;  // quaternion (x, y, z, w) = identity
  return q;
}

}  // namespace poise
