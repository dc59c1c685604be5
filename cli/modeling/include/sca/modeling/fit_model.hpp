#pragma once
// `sca fit`: a URDF's collision geometry -> a two-layer capsule model (the
// collision sidecar, models/asimo/asimo.collision.yaml format) plus the
// numbers of the report (capsule over convex-hull volume per link).
#include <sca/collision/capsule_fit.hpp>
#include <sca/modeling/urdf_geometry.hpp>

#include <ostream>
#include <string>
#include <vector>

namespace sca::modeling {

struct LinkFit {
  std::string link;
  collision::LayerFit layers;
  std::size_t vertices = 0;        ///< points that had to be enclosed (mesh vertices, box corners)
  std::size_t primitives = 0;      ///< URDF spheres/cylinders enclosed exactly
  double hull_volume = 0;          ///< convex hull of the true geometry [m^3] (0: flat or a single primitive)
  double coarse_volume = 0;        ///< [m^3]
  double fine_volume = 0;          ///< union of the fine layer (Monte-Carlo estimate) [m^3]
};

struct ModelFit {
  std::string urdf_path;
  std::vector<LinkFit> links;
  std::vector<std::string> notes;
  double seconds = 0;              ///< wall time of reading + fitting
};

struct FitUrdfOptions {
  GeometryOptions geometry;
  collision::FitOptions fit;
  /// Points handed to the hull of the report per link (subsampled beyond, with
  /// the extreme points kept; the hull then slightly underestimates).
  int max_hull_points = 200000;
};

/// Reads the URDF's collision geometry and fits both layers per link. Throws
/// GeometryError / ModelError.
ModelFit fitUrdf(const std::string& urdf_path, const control::KinematicModel& kin, const FitUrdfOptions& options = {});
ModelFit fitGeometry(const UrdfGeometry& geometry, const FitUrdfOptions& options = {});

/// Writes the sidecar YAML (readSidecar reads it back).
void writeSidecar(const std::string& path, const ModelFit& fit);

/// The per-link report table, then the median and maximum volume ratios.
void printFitReport(const ModelFit& fit, std::ostream& out);

/// Median and maximum of coarse/hull over links with a hull volume.
void volumeRatioStats(const ModelFit& fit, double& median, double& max, bool fine = false);

}  // namespace sca::modeling
