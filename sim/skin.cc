#include "sim/skin.h"

#include <algorithm>
#include <cmath>

#include "core/check.h"
#include "sim/keys.h"

namespace kinsim::sim {
namespace {

void Segment(const std::vector<double>& ts, double a, size_t* i, double* s) {
  KeySegment(ts.size(), a, [&ts](size_t j) { return ts[j]; }, i, s);
}

Eigen::Vector3d Lerp(const std::vector<double>& ts, const std::vector<Eigen::Vector3d>& v, double a) {
  size_t i;
  double s;
  Segment(ts, a, &i, &s);
  return s == 0 ? v[i] : Eigen::Vector3d((1 - s) * v[i] + s * v[i + 1]);
}

Eigen::Quaterniond Slerp(const std::vector<double>& ts, const std::vector<Eigen::Quaterniond>& q, double a) {
  size_t i;
  double s;
  Segment(ts, a, &i, &s);
  return s == 0 ? q[i] : q[i].slerp(s, q[i + 1]);
}

Eigen::Affine3d Trs(const Eigen::Vector3d& t, const Eigen::Quaterniond& r, const Eigen::Vector3d& s) {
  Eigen::Affine3d m = Eigen::Affine3d::Identity();
  m.translate(t);
  m.rotate(r.normalized());
  m.scale(s);
  return m;
}

}  // namespace

double Skin::AnimationTime(double t) const {
  const double a = t * speed + time_offset_s;
  if (!loop || !(duration_s > 0)) return a;
  const double w = std::fmod(a, duration_s);
  return w < 0 ? w + duration_s : w;
}

void JointTransforms(const Skin& skin, double t, std::vector<Eigen::Affine3d>* object_from_joint) {
  const double a = skin.AnimationTime(t);
  const size_t n = skin.joints.size();
  object_from_joint->resize(n);
  // Keyed poses: the two poses around `a`, slerped joint by joint.
  const auto& keys = skin.key_poses;
  size_t k = 0;
  double s = 0;
  if (!keys.empty()) KeySegment(keys.size(), a, [&keys](size_t i) { return keys[i].t; }, &k, &s);
  const KeyPose* p0 = keys.empty() ? nullptr : &keys[k];
  const KeyPose* p1 = keys.empty() ? nullptr : &keys[std::min(k + 1, keys.size() - 1)];
  const double wave = keys.empty() ? 0.0 : (1 - s) * p0->wave + s * p1->wave;
  for (size_t j = 0; j < n; ++j) {
    const Joint& joint = skin.joints[j];
    Eigen::Affine3d local;
    if (p0 != nullptr) {
      Eigen::Quaterniond r = s == 0 ? p0->rotation[j] : p0->rotation[j].slerp(s, p1->rotation[j]);
      Eigen::Vector3d position = joint.position;
      if (j == 0) position = (1 - s) * p0->root_position + s * p1->root_position;
      if (static_cast<int>(j) == skin.wave_joint && wave > 0)
        r = r * Eigen::AngleAxisd(wave * skin.wave_amplitude_rad * std::sin(2 * M_PI * skin.wave_hz * a),
                                  skin.wave_axis);
      local = Trs(position, r, joint.scale);
    } else if (joint.track.empty()) {
      local = Trs(joint.position, joint.rotation, joint.scale);
    } else {
      const JointTrack& tr = joint.track;
      local = Trs(tr.position.empty() ? joint.position : Lerp(tr.position_t, tr.position, a),
                  tr.rotation.empty() ? joint.rotation : Slerp(tr.rotation_t, tr.rotation, a),
                  tr.scale.empty() ? joint.scale : Lerp(tr.scale_t, tr.scale, a));
    }
    (*object_from_joint)[j] = joint.parent < 0 ? local : (*object_from_joint)[joint.parent] * local;
  }
}

void BindTransforms(const Skin& skin, std::vector<Eigen::Affine3d>* object_from_joint) {
  const size_t n = skin.joints.size();
  std::vector<int> bone_of(n, -1);
  for (size_t b = 0; b < skin.bones.size(); ++b)
    if (bone_of[skin.bones[b].joint] < 0) bone_of[skin.bones[b].joint] = static_cast<int>(b);
  object_from_joint->resize(n);
  for (size_t j = 0; j < n; ++j) {
    const Joint& joint = skin.joints[j];
    if (bone_of[j] >= 0) {
      (*object_from_joint)[j] = skin.bones[bone_of[j]].offset.inverse();
    } else {
      const Eigen::Affine3d local = Trs(joint.position, joint.rotation, joint.scale);
      (*object_from_joint)[j] = joint.parent < 0 ? local : (*object_from_joint)[joint.parent] * local;
    }
  }
}

void PoseSkin(const Skin& skin, double t, PosedMesh* out) {
  JointTransforms(skin, t, &out->joint_world);
  SkinVertices(skin, out->joint_world, out);
}

void SkinVertices(const Skin& skin, const std::vector<Eigen::Affine3d>& object_from_joint, PosedMesh* out) {
  out->bone_matrices.resize(skin.bones.size());
  for (size_t b = 0; b < skin.bones.size(); ++b) {
    const Eigen::Affine3d m = object_from_joint[skin.bones[b].joint] * skin.bones[b].offset;
    out->bone_matrices[b] = (skin.scale * m.matrix().topRows<3>()).cast<float>();
  }
  const size_t parts = skin.bind_positions.size();
  out->positions.resize(parts);
  out->normals.resize(parts);
  for (size_t p = 0; p < parts; ++p) {
    const auto& bind_p = skin.bind_positions[p];
    const auto& bind_n = skin.bind_normals[p];
    const auto& inf = skin.influences[p];
    auto& pos = out->positions[p];
    auto& nrm = out->normals[p];
    pos.resize(bind_p.size());
    nrm.resize(bind_p.size());
    for (size_t v = 0; v < bind_p.size(); ++v) {
      const Influence& in = inf[v];
      Eigen::Matrix<float, 3, 4> m = in.weight[0] * out->bone_matrices[in.bone[0]];
      for (int i = 1; i < 4; ++i)
        if (in.weight[i] != 0.f) m += in.weight[i] * out->bone_matrices[in.bone[i]];
      pos[v] = m.leftCols<3>() * bind_p[v] + m.col(3);
      const Eigen::Vector3f n = m.leftCols<3>() * bind_n[v];
      const float len = n.norm();
      nrm[v] = len > 0.f ? Eigen::Vector3f(n / len) : bind_n[v];
    }
  }
}

Mesh WithVertices(const Mesh& topology, const PosedMesh& posed) {
  Mesh m = topology;
  KINSIM_DEMAND(posed.positions.size() == m.parts.size());
  for (size_t p = 0; p < m.parts.size(); ++p) {
    m.parts[p].positions = posed.positions[p];
    m.parts[p].normals = posed.normals[p];
  }
  return m;
}

}  // namespace kinsim::sim
