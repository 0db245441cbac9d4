#include "levysim/vehicle/reference.hpp"

#include <cmath>

namespace levysim {

LegReference::LegReference(const Vec3& p0, const Vec3& d, double L, double v0, double cruise,
                           double a)
    : p0_(p0), d_(d), length_(std::max(0.0, L)), v0_(std::max(0.0, v0)) {
  if (length_ <= 0) return;
  // Phase 1: v0 -> vp at a1; phase 2: cruise at vp; phase 3: vp -> 0 at a3.
  vp_ = cruise;
  double d1 = std::abs(vp_ * vp_ - v0_ * v0_) / (2 * a), d3 = vp_ * vp_ / (2 * a);
  if (d1 + d3 > length_) {
    vp_ = std::sqrt((2 * a * length_ + v0_ * v0_) / 2);
    if (vp_ < v0_) {
      // Cannot stop in time at a: brake harder, from the start.
      vp_ = v0_;
      a3_ = v0_ * v0_ / (2 * length_);
      t1_ = t2_ = 0;
      t3_ = v0_ / a3_;
      s1_ = s2_ = 0;
      return;
    }
    d1 = (vp_ * vp_ - v0_ * v0_) / (2 * a);
    d3 = vp_ * vp_ / (2 * a);
  }
  a1_ = vp_ >= v0_ ? a : -a;
  a3_ = a;
  t1_ = std::abs(vp_ - v0_) / a;
  s1_ = d1;
  s2_ = length_ - d3;
  t2_ = t1_ + (s2_ - s1_) / vp_;
  t3_ = t2_ + vp_ / a;
}

Reference LegReference::at(double tau, double yaw) const {
  double s = 0, v = 0, acc = 0;
  if (length_ <= 0 || tau >= t3_) {
    s = length_;
  } else if (tau < t1_) {
    s = v0_ * tau + 0.5 * a1_ * tau * tau;
    v = v0_ + a1_ * tau;
    acc = a1_;
  } else if (tau < t2_) {
    s = s1_ + vp_ * (tau - t1_);
    v = vp_;
  } else {
    const double u = tau - t2_;
    s = s2_ + vp_ * u - 0.5 * a3_ * u * u;
    v = vp_ - a3_ * u;
    acc = -a3_;
  }
  Reference r;
  r.p = p0_ + s * d_;
  r.v = v * d_;
  r.a = acc * d_;
  r.yaw = yaw;
  return r;
}

}  // namespace levysim
