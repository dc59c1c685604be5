// URDF collision geometry: meshes written by the test (STL ASCII/binary, OBJ,
// COLLADA with up axes), origins, negative scale, package:// resolution,
// missing meshes, urdfdom's silent drop after <capsule>, Pinocchio's capsule
// annotation, floating roots, the manifest's movable chains.
#include <sca/control/robot.hpp>
#include <sca/control/urdf_options.hpp>
#include <sca/modeling/urdf_geometry.hpp>

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

using namespace sca::control;
using namespace sca::modeling;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path;
  TempDir()
      : path(fs::temp_directory_path() / ("sca_geom_" + std::to_string(::getpid()) + "_" +
                                          ::testing::UnitTest::GetInstance()->current_test_info()->name())) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = path / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
};

// A tetrahedron with vertices (0,0,0) (1,0,0) (0,2,0) (0,0,3).
const std::string kStlAscii = R"(solid t
facet normal 0 0 -1
 outer loop
  vertex 0 0 0
  vertex 0 2 0
  vertex 1 0 0
 endloop
endfacet
facet normal 0 -1 0
 outer loop
  vertex 0 0 0
  vertex 1 0 0
  vertex 0 0 3
 endloop
endfacet
facet normal -1 0 0
 outer loop
  vertex 0 0 0
  vertex 0 0 3
  vertex 0 2 0
 endloop
endfacet
facet normal 1 1 1
 outer loop
  vertex 1 0 0
  vertex 0 2 0
  vertex 0 0 3
 endloop
endfacet
endsolid t
)";

std::string stlBinary() {
  const float v[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}, {0, 0, 3}};
  const int f[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  std::string s(80, ' ');
  const std::uint32_t n = 4;
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (const int (&t)[3] : f) {
    const float normal[3] = {0, 0, 0};
    s.append(reinterpret_cast<const char*>(normal), 12);
    for (int k : t) s.append(reinterpret_cast<const char*>(v[k]), 12);
    s.append(2, '\0');
  }
  return s;
}

const std::string kObj = "v 0 0 0\nv 1 0 0\nv 0 2 0\nv 0 0 3\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

std::string dae(const std::string& up) {
  return R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>)" + up + R"(</up_axis></asset>
  <library_geometries><geometry id="g" name="g"><mesh>
    <source id="g-pos"><float_array id="g-pos-array" count="12">0 0 0 1 0 0 0 2 0 0 0 3</float_array>
      <technique_common><accessor source="#g-pos-array" count="4" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
    <vertices id="g-vtx"><input semantic="POSITION" source="#g-pos"/></vertices>
    <triangles count="4"><input semantic="VERTEX" source="#g-vtx" offset="0"/><p>0 2 1 0 1 3 0 3 2 1 2 3</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s" name="s"><node id="n" name="n">
    <instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)";
}

std::string urdfWithLink(const std::string& link_body, const std::string& extra = "") {
  return "<robot name=\"r\">\n<link name=\"base\"/>\n<link name=\"a\">\n" + link_body +
         "\n</link>\n<joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"a\"/>"
         "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n" +
         extra + "</robot>\n";
}

std::string meshCollision(const std::string& file, const std::string& attrs = "", const std::string& origin = "") {
  return "<collision>" + origin + "<geometry><mesh filename=\"" + file + "\" " + attrs + "/></geometry></collision>";
}

bool hasPoint(const std::vector<Vec3>& pts, const Vec3& p) {
  for (const Vec3& q : pts)
    if ((q - p).norm() < 1e-6) return true;
  return false;
}

UrdfGeometry read(const std::string& urdf, const GeometryOptions& o = {}) { return readUrdfGeometry(urdf, loadUrdf(urdf), o); }

}  // namespace

TEST(UrdfGeometry, MeshFormatsGiveTheSameVertices) {
  TempDir d;
  d.write("m/t_ascii.stl", kStlAscii);
  d.write("m/t_bin.stl", stlBinary());
  d.write("m/t.obj", kObj);
  d.write("m/t_z.dae", dae("Z_UP"));
  for (const char* f : {"m/t_ascii.stl", "m/t_bin.stl", "m/t.obj", "m/t_z.dae"}) {
    const std::string urdf = d.write("r.urdf", urdfWithLink(meshCollision(f)));
    const UrdfGeometry g = read(urdf);
    ASSERT_EQ(g.links.size(), 1u) << f;
    const auto& pts = g.links[0].enclose_L.points;
    EXPECT_EQ(g.links[0].vertex_count, 4u) << f;
    for (const Vec3& p : {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 2, 0), Vec3(0, 0, 3)}) EXPECT_TRUE(hasPoint(pts, p)) << f;
  }
}

TEST(UrdfGeometry, OriginAndNegativeScaleMirror) {
  TempDir d;
  d.write("t.stl", kStlAscii);
  const std::string urdf = d.write(
      "r.urdf", urdfWithLink(meshCollision("t.stl", "scale=\"-1 0.5 2\"", "<origin xyz=\"0.1 0 0\" rpy=\"0 0 1.5707963267948966\"/>")));
  const auto pts = read(urdf).links[0].enclose_L.points;
  // (1,0,0) -> scale (-1,0,0) -> rotz90 (0,-1,0) -> +x (0.1,-1,0); (0,2,0) -> (0,1,0) -> (-1,0,0) -> (-0.9,0,0)
  EXPECT_TRUE(hasPoint(pts, Vec3(0.1, -1, 0)));
  EXPECT_TRUE(hasPoint(pts, Vec3(-0.9, 0, 0)));
  EXPECT_TRUE(hasPoint(pts, Vec3(0.1, 0, 6)));
}

TEST(UrdfGeometry, PackageUrisResolveAgainstRoots) {
  TempDir d;
  d.write("share/my_pkg/meshes/t.stl", kStlAscii);
  const std::string urdf = d.write("urdf/r.urdf", urdfWithLink(meshCollision("package://my_pkg/meshes/t.stl")));
  GeometryOptions o;
  o.use_ros_package_path = false;
  EXPECT_THROW(read(urdf, o), GeometryError);
  o.package_paths = {(d.path / "share").string()};
  EXPECT_EQ(read(urdf, o).links[0].vertex_count, 4u);
  o.package_paths = {(d.path / "share" / "my_pkg").string()};  // the package folder itself
  EXPECT_EQ(read(urdf, o).links[0].vertex_count, 4u);
  EXPECT_EQ(resolveMeshUri("package://my_pkg/meshes/t.stl", (d.path / "urdf").string(), {}), "");
  // An ancestor of the URDF named like the package is its root.
  d.write("my_pkg/urdf/r.urdf", "");
  d.write("my_pkg/meshes/t.stl", kStlAscii);
  const std::string found = resolveMeshUri("package://my_pkg/meshes/t.stl", (d.path / "my_pkg" / "urdf").string(), {});
  ASSERT_FALSE(found.empty());
  EXPECT_TRUE(fs::equivalent(found, d.path / "my_pkg" / "meshes" / "t.stl"));
}

TEST(UrdfGeometry, MissingCollisionMeshNamesLinkAndPath) {
  TempDir d;
  const std::string urdf = d.write("r.urdf", urdfWithLink(meshCollision("meshes/nope.stl")));
  try {
    read(urdf);
    FAIL() << "no error";
  } catch (const GeometryError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("link 'a'"), std::string::npos) << m;
    EXPECT_NE(m.find("meshes/nope.stl"), std::string::npos) << m;
    EXPECT_NE(m.find("r.urdf:"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos);
  }
  // A missing visual mesh is ignored.
  d.write("t.stl", kStlAscii);
  const std::string ok = d.write(
      "v.urdf", urdfWithLink("<visual><geometry><mesh filename=\"gone.dae\"/></geometry></visual>" + meshCollision("t.stl")));
  EXPECT_EQ(read(ok).links[0].elements.size(), 1u);
}

TEST(UrdfGeometry, CapsuleTagThatUrdfdomDropsIsReported) {
  TempDir d;
  const std::string urdf = d.write(
      "r.urdf", urdfWithLink("<collision><geometry><box size=\"1 1 1\"/></geometry></collision>\n"
                             "<collision><geometry><capsule radius=\"0.1\" length=\"0.3\"/></geometry></collision>\n"
                             "<collision><geometry><sphere radius=\"0.1\"/></geometry></collision>"));
  try {
    read(urdf);
    FAIL() << "no error";
  } catch (const GeometryError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("has 3 <collision> elements but urdfdom keeps 1"), std::string::npos) << m;
    EXPECT_NE(m.find("<capsule>"), std::string::npos) << m;
    EXPECT_NE(m.find(":5:"), std::string::npos) << m;  // the line of <capsule>
  }
}

TEST(UrdfGeometry, PrimitivesAndPinocchioCapsuleAnnotation) {
  TempDir d;
  const std::string urdf = d.write(
      "r.urdf", urdfWithLink("<collision_checking><capsule name=\"arm\"/></collision_checking>"
                             "<collision name=\"arm\"><origin xyz=\"0 0 0.2\"/><geometry><cylinder radius=\"0.05\" length=\"0.4\"/></geometry></collision>"
                             "<collision name=\"other\"><geometry><cylinder radius=\"0.02\" length=\"0.1\"/></geometry></collision>"
                             "<collision><origin xyz=\"1 0 0\"/><geometry><sphere radius=\"0.1\"/></geometry></collision>"));
  const UrdfGeometry g = read(urdf);
  ASSERT_EQ(g.links[0].elements.size(), 3u);
  EXPECT_TRUE(g.links[0].elements[0].capsule);
  EXPECT_FALSE(g.links[0].elements[1].capsule);
  const auto& caps = g.links[0].enclose_L.capsules;
  ASSERT_EQ(caps.size(), 3u);
  EXPECT_TRUE(caps[0].p0.isApprox(Vec3(0, 0, 0)));
  EXPECT_TRUE(caps[0].p1.isApprox(Vec3(0, 0, 0.4)));
  EXPECT_EQ(caps[0].radius, 0.05);
  EXPECT_EQ(caps[2].p0, Vec3(1, 0, 0));
  EXPECT_EQ(caps[2].p1, Vec3(1, 0, 0));
}

TEST(UrdfGeometry, ColladaUpAxisCheckedAgainstJoints) {
  TempDir d;
  d.write("y.dae", dae("Y_UP"));
  // The child joint sits at z = 3 on link a: with (x,y,z)->(x,-z,y) the mesh
  // vertex (0,0,3) stays... the vertex (0,2,0) goes to (0,0,2) and (0,0,3) to (0,-3,0).
  const std::string extra =
      "<link name=\"b\"/><joint name=\"k\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>"
      "<origin xyz=\"0 -3 0\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n";
  const std::string urdf = d.write("r.urdf", urdfWithLink(meshCollision("y.dae"), extra));
  GeometryOptions o;
  o.collada_up_axis = UpAxis::Honour;
  EXPECT_TRUE(hasPoint(read(urdf, o).links[0].enclose_L.points, Vec3(0, 0, 2)));
  o.collada_up_axis = UpAxis::Ignore;
  EXPECT_TRUE(hasPoint(read(urdf, o).links[0].enclose_L.points, Vec3(0, 2, 0)));
  o.collada_up_axis = UpAxis::Auto;
  const UrdfGeometry g = read(urdf, o);
  EXPECT_TRUE(g.collada_converted);  // the joint at (0,-3,0) is near the converted mesh only
  EXPECT_TRUE(hasPoint(g.links[0].enclose_L.points, Vec3(0, -3, 0)));
  ASSERT_EQ(g.notes.size(), 1u);
}

TEST(UrdfOptions, FloatingRootTreatedAsFixedOnRequest) {
  const std::string xml =
      "<robot name=\"r\">\n<link name=\"world\"/>\n<link name=\"pelvis\"/>\n"
      "<joint name=\"float\" type=\"floating\"><parent link=\"world\"/><child link=\"pelvis\"/></joint>\n"
      "<link name=\"arm\"/>\n<joint name=\"j\" type=\"revolute\"><parent link=\"pelvis\"/><child link=\"arm\"/>"
      "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n</robot>\n";
  EXPECT_THROW(parseUrdf(xml, "f.urdf"), ModelError);  // the default stays an error
  std::vector<std::string> notes;
  UrdfOptions o;
  o.floating_root_as_fixed = true;
  const KinematicModel m = parseUrdf(xml, "f.urdf", o, &notes);
  EXPECT_EQ(m.nq, 1);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("f.urdf:4: joint 'float' is floating"), std::string::npos) << notes[0];
  o.virtual_base = true;
  const KinematicModel v = parseUrdf(xml, "f.urdf", o, &notes);
  EXPECT_EQ(v.nq, 4);
  EXPECT_GE(v.qIndex("virtual_base_yaw"), 0);
  EXPECT_EQ(v.link_names[static_cast<std::size_t>(v.root_link)], "virtual_base_world");
}

TEST(RobotManifest, ChainsLockTheOtherJoints) {
  TempDir d;
  const std::string urdf =
      "<robot name=\"r\"><link name=\"base\"/><link name=\"a\"/><link name=\"b\"/>"
      "<joint name=\"ja\" type=\"revolute\"><parent link=\"base\"/><child link=\"a\"/><axis xyz=\"0 0 1\"/>"
      "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>"
      "<joint name=\"jb\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 1\"/>"
      "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint></robot>";
  d.write("r.urdf", urdf);
  d.write("r.collision.yaml", "links:\n  b:\n    coarse: {type: sphere, center: [0, 0, 0], radius: 0.1}\n");
  d.write("robot.yaml", "urdf: r.urdf\ncollision: r.collision.yaml\neffectors: [b]\nvirtual_base: true\n"
                        "chains: {arm: [jb]}\n");
  const RobotDescription r = loadRobot(d.path.string());
  ASSERT_EQ(r.chains.size(), 1u);
  EXPECT_EQ(r.chains[0].first, "arm");
  EXPECT_EQ(r.walking_q.size(), 3u);
  ASSERT_EQ(r.locked_q.size(), 1u);
  EXPECT_EQ(r.kin.q_names[static_cast<std::size_t>(r.locked_q[0])], "ja");
  d.write("robot.yaml", "urdf: r.urdf\ncollision: r.collision.yaml\neffectors: [b]\nchains: {arm: [nope]}\n");
  EXPECT_THROW(loadRobot(d.path.string()), ModelError);
}
