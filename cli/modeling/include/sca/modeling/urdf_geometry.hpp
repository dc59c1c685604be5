#pragma once
// The collision geometry of a URDF, per link, in the link frame: primitives
// (sphere, cylinder, box) and meshes read through assimp (STL, COLLADA, OBJ,
// anything assimp reads). Visual elements are ignored.
//
// Mesh paths: `package://name/rest` against the search roots (options, then
// ROS_PACKAGE_PATH, then any ancestor folder of the URDF named `name`);
// `file://` and absolute paths as they are; relative paths against the URDF's
// folder. `scale` is applied per axis, negative values mirror.
//
// COLLADA up axis: assimp is told to ignore it (AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION)
// and we decide ourselves, because exporters disagree: with UpAxis::Auto the
// Y_UP -> Z_UP conversion (x, y, z) -> (x, -z, y) is applied when it puts more
// joint origins inside or near (2 cm) the meshes of their parent or child
// links than leaving the meshes alone does (one decision per robot; a note says
// which). iCub's DAE files need the conversion, NASA's Robonaut 2 does not.
//
// Errors (GeometryError, one line "file:line: problem"): a missing collision
// mesh (naming link and path), an unreadable mesh, a geometry urdfdom drops
// (urdfdom 3.0.1 silently loses a link's remaining <collision> elements after
// an unknown tag such as <capsule>: we count the elements ourselves and compare).
#include <sca/collision/capsule_fit.hpp>
#include <sca/control/kinematic_model.hpp>

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace sca::modeling {

struct GeometryError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Bounds on what a collision geometry may be (README, "Bounds"): a mesh
/// holds at most kMaxMeshVertices vertices and kMaxMeshFaces faces (all its
/// sub-meshes together), every vertex within kMaxMeshCoordinate of the mesh
/// origin in the mesh's own units; a <mesh scale> component lies within
/// [kMinMeshScale, kMaxMeshScale] in magnitude; primitive sizes and scaled
/// mesh points lie within kMaxGeometrySize [m].
constexpr std::size_t kMaxMeshVertices = 1000000;
constexpr std::size_t kMaxMeshFaces = 1000000;
constexpr double kMaxMeshCoordinate = 1e6;
constexpr double kMinMeshScale = 1e-6;
constexpr double kMaxMeshScale = 1e3;
constexpr double kMaxGeometrySize = 100.0;

enum class GeometryType { Sphere, Cylinder, Box, Mesh };
enum class UpAxis { Auto, Honour, Ignore };

struct CollisionElement {
  GeometryType type = GeometryType::Mesh;
  std::string name;                ///< the <collision name=...> attribute, may be empty
  int line = 0;                    ///< line of <collision> in the URDF
  control::Pose X_LG = control::Pose::Identity();  ///< geometry frame in the link frame (<origin>)
  double radius = 0, length = 0;                   ///< sphere / cylinder
  control::Vec3 size = control::Vec3::Zero();      ///< box
  bool capsule = false;            ///< cylinder annotated <collision_checking><capsule name=.../> (Pinocchio)
  std::string uri;                 ///< mesh filename as written
  std::string path;                ///< resolved mesh file
  control::Vec3 scale = control::Vec3::Ones();
  std::string up_axis;             ///< COLLADA <up_axis> ("Y_UP", ...), empty for other formats
  std::size_t vertex_count = 0;    ///< mesh vertices read
};

struct LinkGeometry {
  std::string link;
  int line = 0;                                ///< line of <link>
  std::vector<CollisionElement> elements;
  /// What the capsules must enclose, link frame: every mesh vertex, points on
  /// large mesh triangles (1 cm grid) and on box faces, and every mesh and box
  /// face as a triangle; spheres and cylinders (as their enclosing capsule) exactly.
  collision::FitInput enclose_L;
  /// Points on the true surface (meshes, box corners, sampled primitive
  /// surfaces) for the convex-hull volume of the report.
  std::vector<control::Vec3> hull_points_L;
  std::size_t vertex_count = 0;   ///< mesh vertices (in enclose_L.points, after box points)
};

struct GeometryOptions {
  std::vector<std::string> package_paths;   ///< search roots for package:// URIs
  bool use_ros_package_path = true;         ///< also search $ROS_PACKAGE_PATH
  UpAxis collada_up_axis = UpAxis::Auto;
};

struct UrdfGeometry {
  std::string urdf_path;
  std::vector<LinkGeometry> links;   ///< links with at least one <collision>, document order
  std::vector<std::string> notes;    ///< decisions worth telling the user (up axis, package roots)
  bool collada_converted = false;    ///< Y_UP/X_UP COLLADA meshes were turned to Z up
};

/// Reads every link's collision geometry. `kin` (the same URDF) is used for
/// the COLLADA up-axis decision. Throws GeometryError.
UrdfGeometry readUrdfGeometry(const std::string& urdf_path, const control::KinematicModel& kin,
                              const GeometryOptions& options = {});

/// `package://`, `file://`, absolute or relative mesh URI -> existing file;
/// "" when not found. `tried` receives the candidates looked at.
std::string resolveMeshUri(const std::string& uri, const std::string& urdf_dir,
                           const std::vector<std::string>& roots, std::vector<std::string>* tried = nullptr);

/// Vertices of a mesh file in its own frame (assimp node transforms applied,
/// COLLADA up axis NOT applied). `up_axis` receives the COLLADA <up_axis>;
/// `surface` (optional) points on a grid of `spacing` inside triangles longer
/// than that. Throws GeometryError naming the file.
/// `triangles` (optional) receives every face, in the same frame as the vertices.
std::vector<control::Vec3> loadMeshVertices(const std::string& path, std::string* up_axis = nullptr,
                                            std::vector<control::Vec3>* surface = nullptr, double spacing = 0.01,
                                            std::vector<std::array<control::Vec3, 3>>* triangles = nullptr);

/// Rotation taking a COLLADA up axis ("X_UP", "Y_UP", "Z_UP") to Z up.
Eigen::Matrix3d upAxisToZ(const std::string& up_axis);

}  // namespace sca::modeling
