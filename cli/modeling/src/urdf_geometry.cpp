// readUrdfGeometry (see urdf_geometry.hpp): the <collision> elements of every
// link, read with tinyxml2 (line numbers, names, Pinocchio's annotation) and
// cross-checked against urdfdom's count; meshes through assimp.
#include <sca/collision/input_file.hpp>
#include <sca/modeling/urdf_geometry.hpp>

#include <sca/collision/xml_depth.hpp>
#include <sca/control/kinematics.hpp>

#include <assimp/DefaultLogger.hpp>
#include <assimp/Importer.hpp>
#include <assimp/LogStream.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <console_bridge/console.h>
#include <tinyxml2.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <sys/stat.h>

namespace sca::modeling {
using namespace control;  // the robot types (KinematicModel, Vec3, ...) of sca::control
namespace {

std::string folderOf(const std::string& file) {
  const std::size_t slash = file.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : file.substr(0, slash == 0 ? 1 : slash);
}

std::string baseName(std::string p) {
  while (p.size() > 1 && p.back() == '/') p.pop_back();
  const std::size_t slash = p.find_last_of('/');
  return slash == std::string::npos ? p : p.substr(slash + 1);
}

class Fail {
 public:
  explicit Fail(std::string file) : file_(std::move(file)) {}
  [[noreturn]] void operator()(int line, const std::string& problem) const {
    throw GeometryError(file_ + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + problem);
  }

 private:
  std::string file_;
};

/// Numbers of an attribute ("1 2 3"); exactly `n` finite values or an error.
std::vector<double> numbers(const tinyxml2::XMLElement* e, const char* attr, std::size_t n, const Fail& fail,
                            const std::string& what, bool allow_one = false) {
  const char* text = e->Attribute(attr);
  if (!text) fail(e->GetLineNum(), what + ": attribute '" + attr + "' missing");
  std::istringstream is(text);
  std::vector<double> v;
  std::string tok;
  while (is >> tok) {
    char* end = nullptr;
    const double x = std::strtod(tok.c_str(), &end);
    if (end != tok.c_str() + tok.size() || !std::isfinite(x))
      fail(e->GetLineNum(), what + ": " + attr + "='" + text + "' is not a list of finite numbers");
    v.push_back(x);
  }
  if (allow_one && v.size() == 1) v.assign(n, v[0]);
  if (v.size() != n)
    fail(e->GetLineNum(), what + ": " + attr + "='" + text + "' needs " + std::to_string(n) + " numbers");
  return v;
}

double positive(const tinyxml2::XMLElement* e, const char* attr, const Fail& fail, const std::string& what) {
  const double v = numbers(e, attr, 1, fail, what)[0];
  if (!(v > 0)) fail(e->GetLineNum(), what + ": " + attr + " must be > 0");
  if (v > kMaxGeometrySize) fail(e->GetLineNum(), what + ": " + attr + " beyond 100 m");
  return v;
}

/// URDF <origin xyz rpy>: R = Rz(yaw) Ry(pitch) Rx(roll).
Pose origin(const tinyxml2::XMLElement* parent, const Fail& fail, const std::string& what) {
  Pose X = Pose::Identity();
  const tinyxml2::XMLElement* o = parent->FirstChildElement("origin");
  if (!o) return X;
  if (o->Attribute("xyz")) {
    const auto p = numbers(o, "xyz", 3, fail, what + " origin");
    X.translation() = Vec3(p[0], p[1], p[2]);
  }
  if (o->Attribute("rpy")) {
    const auto r = numbers(o, "rpy", 3, fail, what + " origin");
    X.linear() = (Eigen::AngleAxisd(r[2], Vec3::UnitZ()) * Eigen::AngleAxisd(r[1], Vec3::UnitY()) *
                  Eigen::AngleAxisd(r[0], Vec3::UnitX()))
                     .toRotationMatrix();
  }
  return X;
}

/// urdfdom's count of collision elements per link (console output captured).
std::map<std::string, std::size_t> urdfdomCollisionCounts(const std::string& xml) {
  class Quiet : public console_bridge::OutputHandler {
   public:
    void log(const std::string&, console_bridge::LogLevel, const char*, int) override {}
  };
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  Quiet quiet;
  console_bridge::OutputHandler* previous = console_bridge::getOutputHandler();
  console_bridge::useOutputHandler(&quiet);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception&) {
    model.reset();
  }
  console_bridge::useOutputHandler(previous);
  std::map<std::string, std::size_t> counts;
  if (model)
    for (const auto& kv : model->links_) counts[kv.first] = kv.second->collision_array.size();
  return counts;
}

std::string colladaUpAxis(const std::string& path) {
  std::string head;
  collision::readInputFile(path, collision::InputKind::mesh, head);  // checked by loadMeshVertices
  head.resize(std::min<std::size_t>(head.size(), 8192));
  const std::size_t a = head.find("<up_axis>");
  if (a == std::string::npos) return "Y_UP";  // the COLLADA default
  const std::size_t b = head.find("</up_axis>", a);
  std::string v = head.substr(a + 9, b == std::string::npos ? 0 : b - a - 9);
  while (!v.empty() && std::isspace(static_cast<unsigned char>(v.back()))) v.pop_back();
  while (!v.empty() && std::isspace(static_cast<unsigned char>(v.front()))) v.erase(v.begin());
  return v;
}

/// Refuses a scene sca cannot bound: too many vertices or faces, a face
/// index outside its mesh's vertex array, a vertex beyond kMaxMeshCoordinate.
/// Runs before anything walks the faces.
void checkScene(const aiScene* scene, const std::string& path) {
  std::size_t vertices = 0, faces = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    if (!mesh) throw GeometryError(path + ": mesh " + std::to_string(m) + " is empty");
    vertices += mesh->mNumVertices;
    faces += mesh->mNumFaces;
    if (vertices > kMaxMeshVertices || faces > kMaxMeshFaces)
      throw GeometryError(path + ": mesh has more than " + std::to_string(kMaxMeshVertices) + " vertices or " +
                          std::to_string(kMaxMeshFaces) + " faces (the cap; decimate it)");
    if (mesh->mNumVertices > 0 && !mesh->mVertices) throw GeometryError(path + ": mesh " + std::to_string(m) + " has no vertex array");
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      for (unsigned k = 0; k < face.mNumIndices; ++k)
        if (face.mIndices[k] >= mesh->mNumVertices)
          throw GeometryError(path + ": face " + std::to_string(f) + " uses vertex " + std::to_string(face.mIndices[k]) +
                              " but the mesh has " + std::to_string(mesh->mNumVertices) + " vertices");
    }
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        throw GeometryError(path + ": mesh has a vertex that is not finite");
      if (std::abs(p.x) > kMaxMeshCoordinate || std::abs(p.y) > kMaxMeshCoordinate || std::abs(p.z) > kMaxMeshCoordinate)
        throw GeometryError(path + ": mesh vertex " + std::to_string(v) + " lies beyond 1e6 units of the origin");
    }
  }
}

void collectNode(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, std::vector<Vec3>& out,
                 std::vector<Vec3>* surface, double spacing, const std::string& path,
                 std::vector<std::array<Vec3, 3>>* triangles, int depth = 0) {
  if (depth > collision::kMaxXmlDepth) throw GeometryError(path + ": mesh scene graph nested deeper than 64 levels");
  const aiMatrix4x4 X = parent * node->mTransformation;
  for (unsigned m = 0; m < node->mNumMeshes; ++m) {
    if (node->mMeshes[m] >= scene->mNumMeshes) throw GeometryError(path + ": a scene node names a mesh that does not exist");
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
    const std::size_t first = out.size();
    if (out.size() + mesh->mNumVertices > kMaxMeshVertices)  // instanced sub-meshes count once per use
      throw GeometryError(path + ": mesh has more than " + std::to_string(kMaxMeshVertices) +
                          " vertices (the cap; decimate it)");
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D p = X * mesh->mVertices[v];
      out.emplace_back(p.x, p.y, p.z);
      if (!out.back().allFinite() || out.back().cwiseAbs().maxCoeff() > kMaxMeshCoordinate)
        throw GeometryError(path + ": mesh vertex " + std::to_string(v) + " lies beyond 1e6 units of the origin once its node transform is applied");
    }
    if (triangles)
      for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
        const aiFace& face = mesh->mFaces[f];
        if (face.mNumIndices != 3) continue;  // points and lines (aiProcess_Triangulate leaves them): their vertices
        triangles->push_back({out[first + face.mIndices[0]], out[first + face.mIndices[1]], out[first + face.mIndices[2]]});
      }
    if (!surface) continue;
    // Large triangles get points on a barycentric grid: the fine layer splits
    // a link, and a triangle spanning two pieces must be covered in between.
    // The spacing grows until a mesh gets at most kMaxSurface extra points
    // (CAD meshes have long sliver triangles by the thousand).
    constexpr double kMaxSurface = 20000;
    auto longestEdge = [&](const aiFace& face) {
      const Vec3 &a = out[first + face.mIndices[0]], &b = out[first + face.mIndices[1]], &c = out[first + face.mIndices[2]];
      return std::max({(a - b).norm(), (b - c).norm(), (c - a).norm()});
    };
    for (;;) {
      double total = 0;
      for (unsigned f = 0; f < mesh->mNumFaces && total <= kMaxSurface; ++f) {
        if (mesh->mFaces[f].mNumIndices != 3) continue;
        const double n = std::ceil(longestEdge(mesh->mFaces[f]) / spacing);
        if (n >= 2) total += 0.5 * (n + 1) * (n + 2) - 3;
      }
      if (total <= kMaxSurface) break;
      spacing *= 1.5;
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;
      const Vec3 &a = out[first + face.mIndices[0]], &b = out[first + face.mIndices[1]], &c = out[first + face.mIndices[2]];
      const double longest = std::max({(a - b).norm(), (b - c).norm(), (c - a).norm()});
      const int n = static_cast<int>(std::ceil(longest / spacing));
      if (n < 2) continue;
      for (int i = 0; i <= n; ++i)
        for (int j = 0; i + j <= n; ++j) {
          if ((i == 0 && j == 0) || (i == n) || (j == n)) continue;  // the corners are vertices
          surface->push_back(a + (b - a) * (double(i) / n) + (c - a) * (double(j) / n));
        }
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c)
    collectNode(scene, node->mChildren[c], X, out, surface, spacing, path, triangles, depth + 1);
}

/// Sampled surface of a capsule (hemispheres and side) or cylinder for the hull.
void sampleSurface(const Vec3& p0, const Vec3& p1, double r, bool caps, std::vector<Vec3>& out) {
  Vec3 d = p1 - p0;
  const double L = d.norm();
  d = L > 0 ? Vec3(d / L) : Vec3(Vec3::UnitZ());
  const Vec3 u = d.unitOrthogonal(), v = d.cross(u);
  const int n = 24;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    const Vec3 w = std::cos(a) * u + std::sin(a) * v;
    out.push_back(p0 + r * w);
    out.push_back(p1 + r * w);
    if (!caps) continue;
    for (int j = 1; j < 6; ++j) {
      const double b = 0.5 * M_PI * j / 6;
      out.push_back(p0 + r * (std::cos(b) * w - std::sin(b) * d));
      out.push_back(p1 + r * (std::cos(b) * w + std::sin(b) * d));
    }
  }
  if (caps) out.push_back(p0 - r * d), out.push_back(p1 + r * d);
}

/// Counts the errors assimp logs while it imports. Some of its readers log an
/// error and repair the data themselves (the OFF reader moves a face index
/// beyond the vertex array onto the last vertex): a mesh that needed repair
/// is refused rather than fitted as something else.
class ErrorCount : public Assimp::LogStream {
 public:
  void write(const char*) override { ++count; }
  int count = 0;
};

/// assimp's logger, created once without a log file or console output, with
/// `errors` attached; imports are serialised (the logger is global).
std::mutex& importMutex(ErrorCount*& errors) {
  static std::mutex mutex;
  static ErrorCount* stream = [] {
    if (!Assimp::DefaultLogger::isNullLogger()) return static_cast<ErrorCount*>(nullptr);
    Assimp::DefaultLogger::create("", Assimp::Logger::NORMAL, 0);
    auto* s = new ErrorCount;  // owned by the logger
    Assimp::DefaultLogger::get()->attachStream(s, Assimp::Logger::Err);
    return s;
  }();
  errors = stream;
  return mutex;
}

/// Our wording for why assimp gave no scene; its own messages (format
/// internals, member names) are not passed through.
std::string meshProblem(const std::string& assimp_error) {
  std::string e = assimp_error;
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (e.find("no suitable reader") != std::string::npos || e.find("unsupported") != std::string::npos)
    return "not a mesh format sca reads";
  if (e.find("validation") != std::string::npos || e.find("out of range") != std::string::npos ||
      e.find("index") != std::string::npos)
    return "its faces name vertices it does not have";
  if (e.find("empty") != std::string::npos || e.find("too small") != std::string::npos ||
      e.find("no data") != std::string::npos || e.find("no meshes") != std::string::npos)
    return "the file holds no mesh";
  return "corrupt or truncated mesh data";
}

struct MeshRef {
  std::size_t link, element;
  std::vector<Vec3> vertices_M;  // mesh frame, assimp node transforms applied
  std::vector<Vec3> surface_M;   // extra points inside large triangles
  std::vector<std::array<Vec3, 3>> triangles_M;  // every face
  int convert = -1;  // this file's own up-axis choice where its mirrored twin decides it (1/0); -1: the robot's
};

}  // namespace

Eigen::Matrix3d upAxisToZ(const std::string& up_axis) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (up_axis == "Y_UP") R << 1, 0, 0, 0, 0, -1, 0, 1, 0;        // (x, y, z) -> (x, -z, y)
  else if (up_axis == "X_UP") R << 0, 0, -1, 0, 1, 0, 1, 0, 0;   // (x, y, z) -> (-z, y, x)
  return R;
}

std::string resolveMeshUri(const std::string& uri, const std::string& urdf_dir,
                           const std::vector<std::string>& roots, std::vector<std::string>* tried) {
  auto check = [&](const std::string& p) {
    if (tried) tried->push_back(p);
    struct stat st {};
    return ::stat(p.c_str(), &st) == 0;  // a FIFO or device found here is refused by name when loaded
  };
  if (uri.rfind("package://", 0) == 0) {
    const std::string rest = uri.substr(10);
    const std::size_t slash = rest.find('/');
    const std::string pkg = rest.substr(0, slash);
    const std::string sub = slash == std::string::npos ? std::string() : rest.substr(slash + 1);
    std::vector<std::string> all = roots;
    // Any ancestor of the URDF named like the package is its root.
    for (std::string d = urdf_dir; d.size() > 1 && d != "."; d = folderOf(d)) {
      if (baseName(d) == pkg) all.push_back(folderOf(d));
      if (folderOf(d) == d) break;
    }
    for (const std::string& root : all) {
      if (check(root + "/" + pkg + "/" + sub)) return root + "/" + pkg + "/" + sub;
      if (baseName(root) == pkg && check(root + "/" + sub)) return root + "/" + sub;
    }
    return "";
  }
  std::string p = uri.rfind("file://", 0) == 0 ? uri.substr(7) : uri;
  if (p.empty()) return "";
  if (p[0] != '/') p = urdf_dir + "/" + p;
  return check(p) ? p : "";
}

std::vector<Vec3> loadMeshVertices(const std::string& path, std::string* up_axis, std::vector<Vec3>* surface,
                                   double spacing, std::vector<std::array<Vec3, 3>>* triangles) {
  // assimp opens the file by name: check it first (a regular file within the mesh cap).
  const collision::InputCheck c = collision::checkInputFile(path, collision::InputKind::mesh);
  if (c.status == collision::InputStatus::refused) throw GeometryError(c.problem);
  if (c.status != collision::InputStatus::ok) throw GeometryError(path + ": cannot read mesh: cannot open file");
  ErrorCount* errors = nullptr;
  std::lock_guard<std::mutex> lock(importMutex(errors));
  const int errors_before = errors ? errors->count : 0;
  Assimp::Importer importer;
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // ValidateDataStructure: assimp itself refuses indices outside a mesh's
  // vertex array (checkScene repeats the check, and bounds the counts).
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_ValidateDataStructure | aiProcess_JoinIdenticalVertices | aiProcess_Triangulate);
  if (!scene || !scene->mRootNode)
    throw GeometryError(path + ": cannot read mesh (" + meshProblem(importer.GetErrorString()) + ")");
  if (errors && errors->count != errors_before)
    throw GeometryError(path + ": cannot read mesh (the file has errors the reader would have to repair, e.g. a face "
                               "index beyond the vertex array)");
  checkScene(scene, path);
  std::vector<Vec3> out;
  collectNode(scene, scene->mRootNode, aiMatrix4x4(), out, surface, spacing, path, triangles);
  if (out.empty()) throw GeometryError(path + ": mesh has no vertices");
  // assimp keeps a vertex per face where normals differ (STL): drop exact duplicates.
  auto less = [](const Vec3& a, const Vec3& b) {
    return a.x() < b.x() || (a.x() == b.x() && (a.y() < b.y() || (a.y() == b.y() && a.z() < b.z())));
  };
  std::sort(out.begin(), out.end(), less);
  out.erase(std::unique(out.begin(), out.end()), out.end());
  for (const Vec3& p : out)
    if (!p.allFinite()) throw GeometryError(path + ": mesh has a vertex that is not finite");
  std::string ext = path.substr(path.find_last_of('.') + 1);
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (up_axis) *up_axis = ext == "dae" ? colladaUpAxis(path) : std::string();
  return out;
}

namespace {

/// The whole file, read as is.
std::string readFileText(const std::string& urdf_path, const Fail& fail) {
  std::string text;
  const collision::InputCheck c = collision::readInputFile(urdf_path, collision::InputKind::urdf, text);
  if (c.status == collision::InputStatus::refused) throw GeometryError(c.problem);
  if (c.status != collision::InputStatus::ok) fail(0, "cannot open file");
  return text;
}

/// `xml` parsed into `doc`; its root element, which must be <robot>.
const tinyxml2::XMLElement* parseRobot(tinyxml2::XMLDocument& doc, const std::string& xml, const Fail& fail) {
  if (const int deep = collision::xmlDepthExceededLine(xml)) fail(deep, collision::xmlDepthProblem());
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS)
    fail(doc.ErrorLineNum(), collision::xmlErrorProblem(tinyxml2::XMLDocument::ErrorIDToName(doc.ErrorID())));
  const tinyxml2::XMLElement* robot = doc.RootElement();
  if (!robot || std::strcmp(robot->Name(), "robot") != 0) fail(1, "root element must be <robot>");
  return robot;
}

/// The package roots: the options' own, then ROS_PACKAGE_PATH's if asked for.
std::vector<std::string> packageRoots(const GeometryOptions& options) {
  std::vector<std::string> roots = options.package_paths;
  if (options.use_ros_package_path) {
    if (const char* env = std::getenv("ROS_PACKAGE_PATH")) {
      std::istringstream is(env);
      std::string r;
      while (std::getline(is, r, ':'))
        if (!r.empty()) roots.push_back(r);
    }
  }
  return roots;
}

/// Pinocchio: <collision_checking><capsule name="..."/>
std::set<std::string> capsuleNames(const tinyxml2::XMLElement* le) {
  std::set<std::string> capsule_names;
  for (const tinyxml2::XMLElement* cc = le->FirstChildElement("collision_checking"); cc;
       cc = cc->NextSiblingElement("collision_checking"))
    for (const tinyxml2::XMLElement* c = cc->FirstChildElement("capsule"); c; c = c->NextSiblingElement("capsule"))
      if (const char* n = c->Attribute("name")) capsule_names.insert(n);
  return capsule_names;
}

/// Fails when urdfdom keeps fewer <collision> elements of the link than it has.
void checkUrdfdomCount(const tinyxml2::XMLElement* le, const LinkGeometry& lg,
                       const std::map<std::string, std::size_t>& urdfdom_counts, const Fail& fail) {
  std::size_t count = 0;
  for (const tinyxml2::XMLElement* ce = le->FirstChildElement("collision"); ce;
       ce = ce->NextSiblingElement("collision"))
    ++count;
  const auto it = urdfdom_counts.find(lg.link);
  if (it == urdfdom_counts.end() || it->second == count) return;
  // Find the tag urdfdom choked on, to name it.
  std::string culprit;
  int culprit_line = lg.line;
  for (const tinyxml2::XMLElement* ce = le->FirstChildElement("collision"); ce && culprit.empty();
       ce = ce->NextSiblingElement("collision")) {
    const tinyxml2::XMLElement* g = ce->FirstChildElement("geometry");
    const tinyxml2::XMLElement* s = g ? g->FirstChildElement() : nullptr;
    if (!s) culprit = "<collision> without geometry", culprit_line = ce->GetLineNum();
    else if (std::strcmp(s->Name(), "sphere") && std::strcmp(s->Name(), "cylinder") &&
             std::strcmp(s->Name(), "box") && std::strcmp(s->Name(), "mesh"))
      culprit = std::string("unknown geometry <") + s->Name() + ">", culprit_line = s->GetLineNum();
  }
  fail(culprit_line, "link '" + lg.link + "' has " + std::to_string(count) + " <collision> elements but urdfdom keeps " +
                         std::to_string(it->second) + (culprit.empty() ? "" : " (" + culprit + ")") +
                         ": the rest would be silently dropped; use sphere, cylinder, box or mesh "
                         "(a capsule: a cylinder with <collision_checking><capsule name=\"...\"/>)");
}

/// What reading one link's <collision> elements needs to know besides the link.
struct ElementReader {
  const Fail& fail;
  const std::string& dir;                 // the URDF's folder
  const std::vector<std::string>& roots;  // package roots
  std::size_t link_index;                 // where the link will be in UrdfGeometry::links
  std::vector<MeshRef>& meshes;           // the meshes read so far
};

void readSphere(const tinyxml2::XMLElement* s, const std::string& what, const Fail& fail, CollisionElement& el,
                LinkGeometry& lg) {
  el.type = GeometryType::Sphere;
  el.radius = positive(s, "radius", fail, what + " sphere");
  const Vec3 c = el.X_LG.translation();
  lg.enclose_L.capsules.push_back({c, c, el.radius});
  sampleSurface(c, c, el.radius, true, lg.hull_points_L);
}

void readCylinder(const tinyxml2::XMLElement* s, const std::string& what, const Fail& fail,
                  const std::set<std::string>& capsule_names, CollisionElement& el, LinkGeometry& lg) {
  const Pose& X = el.X_LG;
  el.type = GeometryType::Cylinder;
  el.radius = positive(s, "radius", fail, what + " cylinder");
  el.length = positive(s, "length", fail, what + " cylinder");
  el.capsule = !el.name.empty() && capsule_names.count(el.name) > 0;
  // A cylinder lies inside the capsule on its axis with its radius (the
  // exact map the issue asks for); the annotated cylinder IS that capsule
  // (Pinocchio reads it so).
  const Vec3 p0 = X * Vec3(0, 0, -0.5 * el.length), p1 = X * Vec3(0, 0, 0.5 * el.length);
  lg.enclose_L.capsules.push_back({p0, p1, el.radius});
  sampleSurface(p0, p1, el.radius, el.capsule, lg.hull_points_L);
}

void readBox(const tinyxml2::XMLElement* s, const std::string& what, const Fail& fail, CollisionElement& el,
             LinkGeometry& lg) {
  const Pose& X = el.X_LG;
  el.type = GeometryType::Box;
  const auto sz = numbers(s, "size", 3, fail, what + " box");
  el.size = Vec3(sz[0], sz[1], sz[2]);
  if (el.size.cwiseAbs().maxCoeff() > kMaxGeometrySize) fail(s->GetLineNum(), what + " box: size beyond 100 m");
  // Corners (the coarse capsule encloses the box through them) and a
  // grid on the faces (the fine capsules, which split the box, need it).
  const int n = 6;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      for (int k = 0; k <= n; ++k) {
        if (i % n && j % n && k % n) continue;  // interior
        const Vec3 c((i / double(n) - 0.5) * el.size.x(), (j / double(n) - 0.5) * el.size.y(),
                     (k / double(n) - 0.5) * el.size.z());
        lg.enclose_L.points.push_back(X * c);
        lg.hull_points_L.push_back(X * c);
      }
  // The six faces as triangles (two each), so that the fine layer holds every
  // point of them, not only the grid.
  const auto corner = [&](int i, int j, int k) {
    return Vec3(X * Vec3((i - 0.5) * el.size.x(), (j - 0.5) * el.size.y(), (k - 0.5) * el.size.z()));
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      std::array<Vec3, 4> q;
      for (int m = 0; m < 4; ++m) {
        int ijk[3];
        ijk[axis] = side;
        ijk[(axis + 1) % 3] = (m == 1 || m == 2) ? 1 : 0;
        ijk[(axis + 2) % 3] = m >= 2 ? 1 : 0;
        q[static_cast<std::size_t>(m)] = corner(ijk[0], ijk[1], ijk[2]);
      }
      lg.enclose_L.triangles.push_back({q[0], q[1], q[2]});
      lg.enclose_L.triangles.push_back({q[0], q[2], q[3]});
    }
}

void readMesh(const tinyxml2::XMLElement* s, const std::string& what, const ElementReader& r, CollisionElement& el,
              const LinkGeometry& lg) {
  const Fail& fail = r.fail;
  el.type = GeometryType::Mesh;
  const char* fn = s->Attribute("filename");
  if (!fn || !*fn) fail(s->GetLineNum(), what + ": <mesh> without filename");
  el.uri = fn;
  if (s->Attribute("scale")) {
    const auto sc = numbers(s, "scale", 3, fail, what + " mesh", true);
    el.scale = Vec3(sc[0], sc[1], sc[2]);
    if (el.scale.cwiseAbs().minCoeff() == 0) fail(s->GetLineNum(), what + ": mesh scale has a zero component");
    if (el.scale.cwiseAbs().minCoeff() < kMinMeshScale || el.scale.cwiseAbs().maxCoeff() > kMaxMeshScale)
      fail(s->GetLineNum(), what + ": mesh scale '" + s->Attribute("scale") + "' outside [1e-6, 1e3] per axis");
  }
  std::vector<std::string> tried;
  el.path = resolveMeshUri(el.uri, r.dir, r.roots, &tried);
  if (el.path.empty()) {
    std::string looked;
    for (std::size_t i = 0; i < tried.size() && i < 4; ++i) looked += (i ? ", " : "") + tried[i];
    fail(s->GetLineNum(), "link '" + lg.link + "': collision mesh '" + el.uri + "' not found" +
                              (looked.empty() ? std::string(" (no package root: give --package-path)")
                                              : " (looked at " + looked + ")"));
  }
  MeshRef ref{r.link_index, lg.elements.size(), {}, {}, {}};
  try {
    ref.vertices_M = loadMeshVertices(el.path, &el.up_axis, &ref.surface_M, 0.01, &ref.triangles_M);
  } catch (const GeometryError& e) {
    fail(s->GetLineNum(), "link '" + lg.link + "': " + e.what());
  }
  double reach = 0.0;  // farthest scaled vertex from the link origin
  for (const Vec3& p : ref.vertices_M) reach = std::max(reach, (el.X_LG * el.scale.cwiseProduct(p)).norm());
  if (reach > kMaxGeometrySize) {
    std::ostringstream os;
    os << "link '" << lg.link << "': mesh '" << el.uri << "' reaches " << reach << " m from the link origin once scaled: beyond 100 m";
    fail(s->GetLineNum(), os.str());
  }
  el.vertex_count = ref.vertices_M.size();
  r.meshes.push_back(std::move(ref));
}

/// One <collision> element, appended to the link (and its mesh, if any, to r.meshes).
void readCollision(const tinyxml2::XMLElement* ce, const std::set<std::string>& capsule_names,
                   const ElementReader& r, LinkGeometry& lg) {
  const Fail& fail = r.fail;
  CollisionElement el;
  el.line = ce->GetLineNum();
  if (const char* n = ce->Attribute("name")) el.name = n;
  const std::string what = "link '" + lg.link + "' <collision>";
  el.X_LG = origin(ce, fail, what);
  const tinyxml2::XMLElement* g = ce->FirstChildElement("geometry");
  const tinyxml2::XMLElement* s = g ? g->FirstChildElement() : nullptr;
  if (!s) fail(el.line, what + " has no geometry");
  const std::string tag = s->Name();
  if (tag == "sphere") readSphere(s, what, fail, el, lg);
  else if (tag == "cylinder") readCylinder(s, what, fail, capsule_names, el, lg);
  else if (tag == "box") readBox(s, what, fail, el, lg);
  else if (tag == "mesh") readMesh(s, what, r, el, lg);
  else fail(s->GetLineNum(), what + ": unknown geometry <" + tag + ">");
  lg.elements.push_back(el);
}

/// One <link>: its name, line and collision elements.
LinkGeometry readLink(const tinyxml2::XMLElement* le, const std::map<std::string, std::size_t>& urdfdom_counts,
                      const ElementReader& r) {
  const char* lname = le->Attribute("name");
  if (!lname) r.fail(le->GetLineNum(), "<link> without a name");
  LinkGeometry lg;
  lg.link = lname;
  lg.line = le->GetLineNum();
  const std::set<std::string> capsule_names = capsuleNames(le);
  checkUrdfdomCount(le, lg, urdfdom_counts, r.fail);
  for (const tinyxml2::XMLElement* ce = le->FirstChildElement("collision"); ce;
       ce = ce->NextSiblingElement("collision"))
    readCollision(ce, capsule_names, r, lg);
  return lg;
}

/// The mesh points of each link in its frame, COLLADA up axis converted or not;
/// The rotation a mesh's points take: its own up-axis choice where it has
/// one (mirrorUpAxisChoice), else the robot's.
Eigen::Matrix3d meshUp(const MeshRef& m, const CollisionElement& el, bool convert) {
  const bool c = m.convert >= 0 ? m.convert == 1 : convert;
  return c ? upAxisToZ(el.up_axis) : Eigen::Matrix3d::Identity();
}

/// the vertices, or the extra surface points.
std::vector<std::vector<Vec3>> meshPoints(const UrdfGeometry& out, const std::vector<MeshRef>& meshes, bool convert,
                                          bool surface) {
  std::vector<std::vector<Vec3>> per_link(out.links.size());
  for (const MeshRef& m : meshes) {
    const CollisionElement& el = out.links[m.link].elements[m.element];
    const Eigen::Matrix3d U = meshUp(m, el, convert);
    for (const Vec3& p : surface ? m.surface_M : m.vertices_M)
      per_link[m.link].push_back(el.X_LG * (el.scale.cwiseProduct(U * p)));
  }
  return per_link;
}

/// A candidate rule's score: how many movable joints' origins lie within 2 cm
/// of the bounding box of their parent's or child's mesh points `pts`.
int upAxisScore(const UrdfGeometry& out, const KinematicModel& kin, const std::vector<std::vector<Vec3>>& pts) {
  std::map<std::string, std::pair<Vec3, Vec3>> box;
  for (std::size_t l = 0; l < pts.size(); ++l) {
    if (pts[l].empty()) continue;
    Vec3 lo = pts[l][0], hi = pts[l][0];
    for (const Vec3& p : pts[l]) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    box[out.links[l].link] = {lo - Vec3::Constant(0.02), hi + Vec3::Constant(0.02)};
  }
  auto inside = [&](const std::string& link, const Vec3& p) {
    const auto b = box.find(link);
    return b != box.end() && (p.array() >= b->second.first.array()).all() &&
           (p.array() <= b->second.second.array()).all();
  };
  int n = 0;
  for (const Joint& j : kin.joints) {
    if (j.q_index < 0) continue;
    const std::string& parent = kin.link_names[static_cast<std::size_t>(j.parent_link)];
    const std::string& child = kin.link_names[static_cast<std::size_t>(j.child_link)];
    if (inside(parent, j.X_PJ.translation()) || inside(child, Vec3::Zero())) ++n;
  }
  return n;
}

// COLLADA up axis: candidate rules, scored by how many movable joints'
// origins lie within 2 cm of the bounding box of their parent's or child's meshes.
/// Whether to convert the meshes to Z up; sets out.collada_converted and notes the choice.
/// The link named like `link` with its side swapped (l_/r_, left_/right_,
/// L_/R_, left/right as a prefix); "" when it has no side prefix.
std::string twinName(const std::string& link) {
  static const std::pair<const char*, const char*> sides[] = {{"left_", "right_"}, {"l_", "r_"}, {"L_", "R_"}, {"left", "right"}};
  for (const auto& [l, r] : sides) {
    if (link.rfind(l, 0) == 0) return r + link.substr(std::strlen(l));
    if (link.rfind(r, 0) == 0) return l + link.substr(std::strlen(r));
  }
  return "";
}

/// Per file, where the robot's choice breaks a left/right symmetry: a
/// COLLADA file on a sided link and the file of the same element on its twin
/// (twinName) are compared at the zero posture (clamped to the limits) as
/// bounding boxes in the root frame, the twin's mirrored across the root's
/// x-z plane. When they do not mirror with the robot's choice (more than
/// 1 cm apart) and flipping exactly one of the two makes them mirror (within
/// 2 mm) while flipping the other does not, that one file takes the other
/// convention. Exporters mix conventions within one robot: iCub's
/// r_shoulder_1 declares Y_UP like its 27 siblings but is stored Z up, and
/// its own joints do not tell (neither choice puts them on it).
void mirrorUpAxisChoice(UrdfGeometry& out, std::vector<MeshRef>& meshes, const KinematicModel& kin, bool convert) {
  VecX q = VecX::Zero(kin.nq);
  for (int i = 0; i < kin.nq; ++i) q[i] = std::clamp(0.0, kin.q_lower[i], kin.q_upper[i]);
  KinematicData data(kin);
  forwardKinematics(kin, q, data);
  const auto linkIndex = [&](const std::string& name) {
    const auto it = std::find(kin.link_names.begin(), kin.link_names.end(), name);
    return it == kin.link_names.end() ? -1 : static_cast<int>(it - kin.link_names.begin());
  };
  const auto box = [&](const MeshRef& m, bool c, bool mirrored) {
    const CollisionElement& el = out.links[m.link].elements[m.element];
    const Eigen::Matrix3d U = c ? upAxisToZ(el.up_axis) : Eigen::Matrix3d::Identity();
    const Pose& X = data.X_WL[static_cast<std::size_t>(linkIndex(out.links[m.link].link))];
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const Vec3& p : m.vertices_M) {
      Vec3 x = X * (el.X_LG * (el.scale.cwiseProduct(U * p)));
      if (mirrored) x.y() = -x.y();
      lo = lo.cwiseMin(x), hi = hi.cwiseMax(x);
    }
    return std::pair<Vec3, Vec3>{lo, hi};
  };
  const auto apart = [&](const MeshRef& a, bool ca, const MeshRef& b, bool cb) {
    const auto [la, ha] = box(a, ca, false);
    const auto [lb, hb] = box(b, cb, true);
    return std::max((la - lb).cwiseAbs().maxCoeff(), (ha - hb).cwiseAbs().maxCoeff());
  };
  const auto sided = [&](const MeshRef& m) {
    const std::string& up = out.links[m.link].elements[m.element].up_axis;
    return !up.empty() && up != "Z_UP" && m.convert < 0 && linkIndex(out.links[m.link].link) >= 0;
  };
  for (MeshRef& a : meshes) {
    if (!sided(a)) continue;
    const std::string twin = twinName(out.links[a.link].link);
    if (twin.empty() || linkIndex(twin) < 0) continue;
    for (MeshRef& b : meshes) {
      if (&b == &a || !sided(b) || out.links[b.link].link != twin || b.element != a.element) continue;
      if (!(apart(a, convert, b, convert) > 0.01)) break;
      const double flip_a = apart(a, !convert, b, convert), flip_b = apart(a, convert, b, !convert);
      MeshRef* flip = flip_a < 0.002 && flip_b > 0.01 ? &a : flip_b < 0.002 && flip_a > 0.01 ? &b : nullptr;
      if (flip) {
        flip->convert = convert ? 0 : 1;
        const CollisionElement& el = out.links[flip->link].elements[flip->element];
        std::ostringstream note;
        note << "COLLADA mesh " << el.path << " (link '" << out.links[flip->link].link << "'): "
             << (convert ? "up axis ignored" : "converted to Z up")
             << ", unlike the others: so it mirrors its twin's mesh (within 2 mm)";
        out.notes.push_back(note.str());
      }
      break;
    }
  }
}

bool chooseUpAxisConversion(UrdfGeometry& out, std::vector<MeshRef>& meshes, const KinematicModel& kin,
                            const GeometryOptions& options) {
  bool any_up = false;
  for (const MeshRef& m : meshes) {
    const std::string& up = out.links[m.link].elements[m.element].up_axis;
    any_up = any_up || (!up.empty() && up != "Z_UP");
  }
  bool convert = options.collada_up_axis == UpAxis::Honour;
  if (any_up && options.collada_up_axis == UpAxis::Auto) {
    const int with = upAxisScore(out, kin, meshPoints(out, meshes, true, false)),
              without = upAxisScore(out, kin, meshPoints(out, meshes, false, false));
    convert = with >= without;
    std::ostringstream os;
    os << "COLLADA meshes declare a non-Z up axis: " << (convert ? "converted to Z up" : "up axis ignored") << " ("
       << with << " movable joint origins within 2 cm of their links' meshes with the conversion, " << without
       << " without)";
    out.notes.push_back(os.str());
    mirrorUpAxisChoice(out, meshes, kin, convert);
  }
  out.collada_converted = convert && any_up;
  return convert;
}

/// The mesh points join each link's enclosure and hull point sets.
void addMeshPoints(UrdfGeometry& out, const std::vector<MeshRef>& meshes, bool convert) {
  const auto pts = meshPoints(out, meshes, convert, false), extra = meshPoints(out, meshes, convert, true);
  for (std::size_t l = 0; l < pts.size(); ++l) {
    auto& lg = out.links[l];
    lg.vertex_count = pts[l].size();
    lg.enclose_L.points.insert(lg.enclose_L.points.end(), pts[l].begin(), pts[l].end());
    lg.enclose_L.points.insert(lg.enclose_L.points.end(), extra[l].begin(), extra[l].end());
    lg.hull_points_L.insert(lg.hull_points_L.end(), pts[l].begin(), pts[l].end());
  }
  for (const MeshRef& m : meshes) {
    const CollisionElement& el = out.links[m.link].elements[m.element];
    const Eigen::Matrix3d U = meshUp(m, el, convert);
    auto& tris = out.links[m.link].enclose_L.triangles;
    for (const auto& t : m.triangles_M) {
      std::array<Vec3, 3> tl;
      for (int k = 0; k < 3; ++k) tl[static_cast<std::size_t>(k)] = el.X_LG * (el.scale.cwiseProduct(U * t[static_cast<std::size_t>(k)]));
      tris.push_back(tl);
    }
  }
}

}  // namespace

UrdfGeometry readUrdfGeometry(const std::string& urdf_path, const KinematicModel& kin, const GeometryOptions& options) {
  const Fail fail(urdf_path);
  const std::string xml = readFileText(urdf_path, fail);
  tinyxml2::XMLDocument doc;
  const tinyxml2::XMLElement* robot = parseRobot(doc, xml, fail);

  const std::vector<std::string> roots = packageRoots(options);
  const std::string dir = folderOf(urdf_path);
  const std::map<std::string, std::size_t> urdfdom_counts = urdfdomCollisionCounts(xml);

  UrdfGeometry out;
  out.urdf_path = urdf_path;
  std::vector<MeshRef> meshes;
  for (const tinyxml2::XMLElement* le = robot->FirstChildElement("link"); le; le = le->NextSiblingElement("link")) {
    LinkGeometry lg = readLink(le, urdfdom_counts, ElementReader{fail, dir, roots, out.links.size(), meshes});
    if (!lg.elements.empty()) out.links.push_back(std::move(lg));
  }

  const bool convert = chooseUpAxisConversion(out, meshes, kin, options);
  addMeshPoints(out, meshes, convert);
  return out;
}

}  // namespace sca::modeling
