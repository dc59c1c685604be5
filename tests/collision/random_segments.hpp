#pragma once
// Random segment pairs covering the cases where closest-point code breaks:
// general position, near-parallel, exactly parallel (and collinear), crossing,
// touching, zero length (one or both), at scales from millimetres to metres.
#include <Eigen/Core>

#include <random>

namespace sca::collision::test {

enum class SegCase { General, NearParallel, Parallel, Collinear, Crossing, Touching, ZeroLength, Count };

inline const char* segCaseName(SegCase c) {
  switch (c) {
    case SegCase::General: return "general";
    case SegCase::NearParallel: return "near-parallel";
    case SegCase::Parallel: return "parallel";
    case SegCase::Collinear: return "collinear";
    case SegCase::Crossing: return "crossing";
    case SegCase::Touching: return "touching";
    case SegCase::ZeroLength: return "zero-length";
    default: return "?";
  }
}

struct SegPair {
  Eigen::Vector3d p0, p1, q0, q1;
  SegCase kind;
};

class SegmentPairGenerator {
 public:
  explicit SegmentPairGenerator(unsigned seed) : rng_(seed) {}

  double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  Eigen::Vector3d vec(double s) { return Eigen::Vector3d(uni(-s, s), uni(-s, s), uni(-s, s)); }
  Eigen::Vector3d dir() {
    Eigen::Vector3d d;
    do d = vec(1.0);
    while (d.norm() < 0.1 || d.norm() > 1.0);
    return d.normalized();
  }
  double scale() { return std::pow(10.0, uni(-2.5, 1.0)); }  // 3 mm .. 10 m

  SegPair make(SegCase kind) {
    const double L = scale();
    SegPair sp{vec(L), {}, {}, {}, kind};
    const Eigen::Vector3d u = dir();
    sp.p1 = sp.p0 + uni(0.05, 1.0) * L * u;
    switch (kind) {
      case SegCase::General:
        sp.q0 = sp.p0 + vec(L);
        sp.q1 = sp.q0 + vec(L);
        break;
      case SegCase::NearParallel: {
        const double angle = std::pow(10.0, uni(-13.0, -2.0));
        const Eigen::Vector3d v = (u + angle * dir().cross(u)).normalized() * (uni(0, 1) < 0.5 ? -1 : 1);
        sp.q0 = sp.p0 + vec(L) * (uni(0, 1) < 0.5 ? 1e-3 : 1.0);
        sp.q1 = sp.q0 + uni(0.05, 1.0) * L * v;
        break;
      }
      case SegCase::Parallel:
        sp.q0 = sp.p0 + vec(L);
        sp.q1 = sp.q0 + uni(-1.0, 1.0) * (sp.p1 - sp.p0);
        break;
      case SegCase::Collinear:
        sp.q0 = sp.p0 + uni(-1.5, 1.5) * (sp.p1 - sp.p0);
        sp.q1 = sp.p0 + uni(-1.5, 1.5) * (sp.p1 - sp.p0);
        break;
      case SegCase::Crossing: {
        const Eigen::Vector3d x = sp.p0 + uni(0, 1) * (sp.p1 - sp.p0);
        const Eigen::Vector3d v = dir();
        const double a = uni(0, 1) * L, b = uni(0, 1) * L;
        sp.q0 = x - a * v;
        sp.q1 = x + b * v;
        break;
      }
      case SegCase::Touching: {
        // an end point of Q on P (or coincident end points)
        const double s = uni(0, 1) < 0.3 ? (uni(0, 1) < 0.5 ? 0.0 : 1.0) : uni(0, 1);
        sp.q0 = sp.p0 + s * (sp.p1 - sp.p0);
        sp.q1 = sp.q0 + vec(L);
        break;
      }
      case SegCase::ZeroLength: {
        const int which = static_cast<int>(uni(0, 3));
        sp.q0 = sp.p0 + vec(L);
        sp.q1 = sp.q0 + vec(L);
        if (which == 0 || which == 2) sp.p1 = sp.p0;
        if (which == 1 || which == 2) sp.q1 = sp.q0;
        break;
      }
      default: break;
    }
    if (uni(0, 1) < 0.5) std::swap(sp.q0, sp.q1);
    return sp;
  }

 private:
  std::mt19937_64 rng_;
};

}  // namespace sca::collision::test
