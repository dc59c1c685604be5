// fitUrdf / writeSidecar (see fit_model.hpp).
#include <sca/collision/output_file.hpp>
#include <sca/modeling/fit_model.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <iomanip>
#include <random>

namespace sca::modeling {
using namespace control;  // the robot types (KinematicModel, Vec3, ...) of sca::control
namespace {

/// Hull input: the extreme points of 98 directions plus a random subsample.
std::vector<Vec3> hullSample(const std::vector<Vec3>& pts, int max_points) {
  if (static_cast<int>(pts.size()) <= max_points) return pts;
  std::vector<Vec3> out;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j)
      for (int k = -2; k <= 2; ++k) {
        if (std::max({std::abs(i), std::abs(j), std::abs(k)}) != 2) continue;
        const Vec3 d = Vec3(i, j, k).normalized();
        std::size_t best = 0;
        for (std::size_t n = 1; n < pts.size(); ++n)
          if (d.dot(pts[n]) > d.dot(pts[best])) best = n;
        out.push_back(pts[best]);
      }
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<std::size_t> pick(0, pts.size() - 1);
  while (static_cast<int>(out.size()) < max_points) out.push_back(pts[pick(rng)]);
  return out;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", std::abs(v) < 5e-10 ? 0.0 : v);
  return buf;
}
std::string vec(const Vec3& p) { return "[" + num(p.x()) + ", " + num(p.y()) + ", " + num(p.z()) + "]"; }

std::string primitive(const collision::Capsule& c, const std::string& name) {
  std::string s = c.p0 == c.p1 ? "{type: sphere, center: " + vec(c.p0)
                               : "{type: capsule, p0: " + vec(c.p0) + ", p1: " + vec(c.p1);
  s += ", radius: " + num(c.radius);
  if (!name.empty()) s += ", name: " + name;
  return s + "}";
}

}  // namespace

ModelFit fitGeometry(const UrdfGeometry& geometry, const FitUrdfOptions& options) {
  ModelFit out;
  out.urdf_path = geometry.urdf_path;
  out.notes = geometry.notes;
  for (const LinkGeometry& lg : geometry.links) {
    LinkFit lf;
    lf.link = lg.link;
    lf.vertices = lg.enclose_L.points.size();  // vertices + surface samples
    lf.primitives = lg.enclose_L.capsules.size();
    lf.layers = collision::fitLayers(lg.enclose_L, options.fit);
    // A lone sphere or capsule-annotated cylinder is its own hull; a lone
    // cylinder's hull is the cylinder. Otherwise the hull of the samples.
    if (lg.elements.size() == 1 && lg.elements[0].type == GeometryType::Sphere) {
      lf.hull_volume = collision::Capsule{Vec3::Zero(), Vec3::Zero(), lg.elements[0].radius}.volume();
    } else if (lg.elements.size() == 1 && lg.elements[0].type == GeometryType::Cylinder) {
      const auto& e = lg.elements[0];
      lf.hull_volume = e.capsule ? collision::Capsule{Vec3::Zero(), Vec3::UnitZ() * e.length, e.radius}.volume()
                                 : M_PI * e.radius * e.radius * e.length;
    } else {
      lf.hull_volume = collision::convexHullVolume(hullSample(lg.hull_points_L, options.max_hull_points));
    }
    lf.coarse_volume = lf.layers.coarse.volume();
    lf.fine_volume = lf.layers.fine.size() == 1 ? lf.layers.fine[0].volume()
                                                 : collision::unionVolume(lf.layers.fine, options.fit.seed);
    out.links.push_back(std::move(lf));
  }
  return out;
}

ModelFit fitUrdf(const std::string& urdf_path, const KinematicModel& kin, const FitUrdfOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const UrdfGeometry geometry = readUrdfGeometry(urdf_path, kin, options.geometry);
  ModelFit out = fitGeometry(geometry, options);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

void writeSidecar(const std::string& path, const ModelFit& fit) {
  std::ostringstream os;
  os << "# Collision model fitted by `sca fit` from " << fit.urdf_path << "\n"
     << "# coarse: one capsule per link enclosing every collision vertex and the fine layer;\n"
     << "# fine: up to K capsules that together enclose every collision vertex.\n";
  for (const std::string& n : fit.notes) os << "# note: " << n << "\n";
  os << "links:\n";
  for (const LinkFit& lf : fit.links) {
    os << "  " << lf.link << ":\n";
    os << "    coarse: " << primitive(lf.layers.coarse, "") << "\n";
    os << "    fine:\n";
    for (std::size_t i = 0; i < lf.layers.fine.size(); ++i)
      os << "      - " << primitive(lf.layers.fine[i], "f" + std::to_string(i)) << "\n";
  }
  collision::writeOutputFile(path, os.str());  // a temporary renamed into place; WriteError on failure
}

void volumeRatioStats(const ModelFit& fit, double& median, double& max, bool fine) {
  std::vector<double> r;
  for (const LinkFit& lf : fit.links)
    if (lf.hull_volume > 0) r.push_back((fine ? lf.fine_volume : lf.coarse_volume) / lf.hull_volume);
  std::sort(r.begin(), r.end());
  median = r.empty() ? 0 : (r.size() % 2 ? r[r.size() / 2] : 0.5 * (r[r.size() / 2 - 1] + r[r.size() / 2]));
  max = r.empty() ? 0 : r.back();
}

void printFitReport(const ModelFit& fit, std::ostream& out) {
  out << std::left << std::setw(28) << "link" << std::right << std::setw(9) << "vertices" << std::setw(6) << "prims"
      << std::setw(6) << "fine" << std::setw(12) << "hull[cm3]" << std::setw(13) << "coarse/hull" << std::setw(11)
      << "fine/hull" << "\n";
  for (const LinkFit& lf : fit.links) {
    out << std::left << std::setw(28) << lf.link << std::right << std::setw(9) << lf.vertices << std::setw(6)
        << lf.primitives << std::setw(6) << lf.layers.fine.size() << std::setw(12) << std::fixed
        << std::setprecision(1) << lf.hull_volume * 1e6 << std::setprecision(2);
    if (lf.hull_volume > 0)
      out << std::setw(13) << lf.coarse_volume / lf.hull_volume << std::setw(11) << lf.fine_volume / lf.hull_volume;
    else
      out << std::setw(13) << "n/a" << std::setw(11) << "n/a";
    out << "\n" << std::defaultfloat;
  }
  std::size_t fine = 0;
  for (const LinkFit& lf : fit.links) fine += lf.layers.fine.size();
  double med = 0, mx = 0, fmed = 0, fmx = 0;
  volumeRatioStats(fit, med, mx);
  volumeRatioStats(fit, fmed, fmx, true);
  out << fit.links.size() << " links with geometry: " << fit.links.size() << " coarse, " << fine
      << " fine primitives; capsule/hull volume: coarse median " << std::setprecision(3) << med << " max " << mx
      << ", fine median " << fmed << " max " << fmx << std::defaultfloat << "\n";
}

}  // namespace sca::modeling
