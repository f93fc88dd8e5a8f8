#pragma once
// Forward kinematics written once for double and for Ceres' Jets (IK differentiates it).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "tograsp/hand/hand_model.hpp"

namespace tograsp::hand::detail {

template <class T>
using M3 = Eigen::Matrix<T, 3, 3>;
template <class T>
using V3 = Eigen::Matrix<T, 3, 1>;

template <class T>
M3<T> rot(int axis, const T& angle) {
  using std::cos;
  using std::sin;
  const T c = cos(angle), s = sin(angle);
  M3<T> r = M3<T>::Identity();
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;
  r(i, i) = c, r(i, j) = -s, r(j, i) = s, r(j, j) = c;
  return r;
}

// Flexion about the local -y axis: positive angles curl x towards +z.
template <class T>
M3<T> flex(const T& angle) {
  return rot<T>(1, -angle);
}

// Joint positions along every finger in the hand frame: out[f][0..3] = base, then the three
// joints after it (MCP, PIP, DIP, TIP; thumb CMC, MCP, IP, TIP). Also returns the segment
// frames when `frames` is given (rotation of the frame at out[f][k], k = 0..2).
template <class T>
void finger_chain(const HandModel& model, const T* beta, const T& scale,
                  std::array<std::array<V3<T>, 4>, 5>& out,
                  std::array<std::array<M3<T>, 3>, 5>* frames = nullptr) {
  for (int f = 0; f < 5; ++f) {
    const auto& len = model.segment_lengths()[f];
    const M3<T> base = model.base_rotations()[f].template cast<T>();
    M3<T> r;
    if (f == kThumb) {
      r = base * rot<T>(2, beta[1]) * flex<T>(beta[0]) * rot<T>(0, beta[2]);
    } else {
      const int o = 5 + 4 * (f - 1);
      r = base * rot<T>(2, beta[o + 1]) * flex<T>(beta[o]);
    }
    V3<T> p = model.bases()[f].template cast<T>() * scale;
    out[f][0] = p;
    for (int k = 0; k < 3; ++k) {
      if (k > 0) {
        const int index = f == kThumb ? 2 + k : 5 + 4 * (f - 1) + k + 1;
        r = r * flex<T>(beta[index]);
      }
      if (frames) (*frames)[f][k] = r;
      p = p + r.col(0) * T(len[k]) * scale;
      out[f][k + 1] = p;
    }
  }
}

// FHB order: wrist, 5 bases, then (PIP, DIP, TIP) per finger.
template <class T>
void keypoints(const HandModel& model, const T* beta, const T& scale, V3<T>* kp) {
  std::array<std::array<V3<T>, 4>, 5> chain;
  finger_chain<T>(model, beta, scale, chain);
  kp[0] = V3<T>::Zero();
  for (int f = 0; f < 5; ++f) {
    kp[1 + f] = chain[f][0];
    for (int k = 0; k < 3; ++k) kp[6 + 3 * f + k] = chain[f][k + 1];
  }
}

}  // namespace tograsp::hand::detail
