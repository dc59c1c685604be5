// The parser, meaning and message catalogue: hostile input for the third-party
// parsers (deeply nested XML, meshes with bad indices, huge or absurd meshes),
// input that is well-formed but meaningless (a fine primitive outside its
// coarse one, an effector nothing moves, a model without a pair to measure,
// non-positive durations and clearances, seeds beyond 64 bits, absurd sizes and
// scales), and the wording of the messages (one line, our words, never a
// library's). Every row runs the real binary (SCA_BINARY) on a scratch copy of
// the bundled ASIMO model or on a small generated robot and must give exit
// code 2, exactly one line on stderr naming the file to blame (and the line,
// found independently in the broken text) and the expected problem, no
// library wording, nothing new in the scratch folder and every input byte for
// byte as it was.
#include "../cli/cli_test_util.hpp"

#include <gtest/gtest.h>

#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using sca::testing::readText;
using sca::testing::Result;
using sca::testing::writeText;

// ---- generated meshes ----

std::string binaryStl(const std::vector<std::array<float, 9>>& tris, std::uint32_t claimed) {
  std::string s(80, '\0');
  s.append(reinterpret_cast<const char*>(&claimed), 4);
  for (const auto& t : tris) {
    const float normal[3] = {0, 0, 1};
    s.append(reinterpret_cast<const char*>(normal), 12);
    s.append(reinterpret_cast<const char*>(t.data()), 36);
    s.append(2, '\0');
  }
  return s;
}
std::string binaryStl(const std::vector<std::array<float, 9>>& tris) {
  return binaryStl(tris, static_cast<std::uint32_t>(tris.size()));
}
const std::array<float, 9> kTri = {0, 0, 0, 0.1f, 0, 0, 0, 0.1f, 0};

const char* kObjTetra = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n";

/// A two-link robot whose arm's collision is `geometry` (one URDF element).
std::string twoLinkUrdf(const std::string& geometry) {
  return "<?xml version=\"1.0\"?>\n<robot name=\"two\">\n  <link name=\"base\"/>\n  <link name=\"arm\">\n"
         "    <collision>\n      <geometry>\n        " +
         geometry +
         "\n      </geometry>\n    </collision>\n  </link>\n"
         "  <joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/><axis xyz=\"0 0 1\"/>\n"
         "    <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n</robot>\n";
}

std::string nested(int depth, bool close) {
  std::string s;
  for (int i = 0; i < depth; ++i) s += "<a>";
  if (close)
    for (int i = 0; i < depth; ++i) s += "</a>";
  return s;
}

// ---- the scratch folder ----

const char* kSrdf =
    "<?xml version=\"1.0\"?>\n<robot name=\"asimo\">\n"
    "  <disable_collisions link1=\"l_hand\" link2=\"r_hand\" reason=\"Never\"/>\n</robot>\n";
const char* kTarget =
    "robot: model\nduration: 1.0\nepisodes:\n  - name: a\n    targets:\n"
    "      - {t: 0.0, effector: l_hand, position: [0.3, 0.2, 0.9]}\n";

/// model/ (a copy of models/asimo with an SRDF), target.yaml, and whatever a row writes.
class Scratch : public sca::testing::Scratch {
 public:
  Scratch() {
    fs::create_directories(dir() / "model");
    const fs::path asimo = fs::path(SCA_SOURCE_DIR) / "models" / "asimo";
    for (const char* f : {"robot.yaml", "asimo.urdf", "asimo.collision.yaml"}) fs::copy_file(asimo / f, dir() / "model" / f);
    writeText(dir() / "model" / "robot.yaml", readText(dir() / "model" / "robot.yaml") + "srdf: asimo.srdf\n");
    writeText(dir() / "model" / "asimo.srdf", kSrdf);
    writeText(dir() / "target.yaml", kTarget);
  }
  fs::path path(const std::string& rel) const { return dir() / rel; }
  std::string text(const std::string& rel) const { return readText(path(rel)); }
  void write(const std::string& rel, const std::string& t) const { writeText(path(rel), t); }
  /// Replaces the first `a` in file `rel` by `b`; false when `a` is not there.
  bool replace(const std::string& rel, const std::string& a, const std::string& b) const {
    std::string t = text(rel);
    const auto at = t.find(a);
    if (at == std::string::npos) return false;
    t.replace(at, a.size(), b);
    write(rel, t);
    return true;
  }
  std::string subst(const std::string& a) const {
    if (a == "MODEL") return (dir() / "model").string();
    if (a == "TARGET") return (dir() / "target.yaml").string();
    if (a == "OUT") return (dir() / "out").string();
    if (a.rfind("DIR/", 0) == 0) return (dir() / a.substr(4)).string();
    return a;
  }
  /// Every file under the folder and its bytes.
  std::map<std::string, std::string> snapshot() const {
    std::map<std::string, std::string> m;
    for (const auto& e : fs::recursive_directory_iterator(dir()))
      if (e.is_regular_file()) m[e.path().string()] = readText(e.path());
    return m;
  }
};

int lineOf(const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  if (at == std::string::npos) return -1;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

/// Wording of the libraries underneath that must never reach the user.
const char* const kLibraryWording[] = {
    "std::bad_alloc", "bad_alloc", "yaml-cpp", "XML Error", "Error parsing", "Error document", "TiXml", "tinyxml",
    "XML_ERROR", "assimp", "Assimp", "AI_", "Element name", "Validation", "terminate called", "what():",
    "basic_string", "vector::", "'g0'", " geom ", "mj_", "MuJoCo error", "Unable to parse component"};

using Setup = std::function<bool(const Scratch&)>;  ///< false: the row does not fit the base files

struct Row {
  const char* name;
  const char* category;            ///< "parsers", "meaning" or "messages"
  Setup setup;                     ///< breaks one thing
  std::vector<std::string> args;   ///< MODEL, TARGET, OUT, DIR/x substituted
  const char* blamed;              ///< file (relative to the scratch folder) the message must name, "" none
  const char* at;                  ///< text in that file whose line the message must give, "" none
  const char* problem;             ///< substring of the message
};

const std::vector<std::string> kBatch = {"batch", "--robot", "MODEL", "--random", "1", "--out", "OUT"};
const std::vector<std::string> kRun = {"run", "TARGET", "--out", "OUT"};
const std::vector<std::string> kFit = {"fit", "DIR/two.urdf", "-o", "DIR/two.collision.yaml"};

Setup urdfEdit(std::string a, std::string b) {
  return [a, b](const Scratch& s) { return s.replace("model/asimo.urdf", a, b); };
}
Setup sidecarEdit(std::string a, std::string b) {
  return [a, b](const Scratch& s) { return s.replace("model/asimo.collision.yaml", a, b); };
}
Setup manifestEdit(std::string a, std::string b) {
  return [a, b](const Scratch& s) { return s.replace("model/robot.yaml", a, b); };
}
Setup targetEdit(std::string a, std::string b) {
  return [a, b](const Scratch& s) { return s.replace("target.yaml", a, b); };
}
/// two.urdf with `geometry` on its arm, and `mesh` written to DIR/<file> (when given).
Setup fitCase(std::string geometry, std::string file = "", std::string mesh = "") {
  return [geometry, file, mesh](const Scratch& s) {
    s.write("two.urdf", twoLinkUrdf(geometry));
    if (!file.empty()) s.write(file, mesh);
    return true;
  };
}
Setup fitMesh(const std::string& file, const std::string& mesh, const std::string& scale = "") {
  return fitCase("<mesh filename=\"" + file + "\"" + (scale.empty() ? "" : " scale=\"" + scale + "\"") + "/>", file, mesh);
}
/// An SRDF that disables every pair of ASIMO's links with geometry.
Setup disableAllPairs() {
  return [](const Scratch& s) {
    const char* links[] = {"pelvis", "l_thigh", "r_thigh", "l_shin", "r_shin", "l_foot", "r_foot", "torso", "head",
                           "l_upper_arm", "r_upper_arm", "l_forearm", "r_forearm", "l_hand", "r_hand"};
    std::string x = "<?xml version=\"1.0\"?>\n<robot name=\"asimo\">\n";
    for (const char* a : links)
      for (const char* b : links)
        if (std::strcmp(a, b) < 0)
          x += std::string("  <disable_collisions link1=\"") + a + "\" link2=\"" + b + "\" reason=\"Never\"/>\n";
    s.write("model/asimo.srdf", x + "</robot>\n");
    return true;
  };
}
Setup nothing() {
  return [](const Scratch&) { return true; };
}

std::vector<Row> rows() {
  std::vector<Row> r;
  // ---------------- 1. third-party parsers ----------------
  r.push_back({"urdf_nested_65", "parsers",
               urdfEdit("<link name=\"l_hand\"/>", "<link name=\"l_hand\">" + nested(63, true) + "</link>"), kBatch,
               "model/asimo.urdf", "<link name=\"l_hand\">", "XML elements nested deeper than 64 levels"});
  r.push_back({"urdf_nested_100000", "parsers", urdfEdit("<link name=\"l_hand\"/>", "<link name=\"l_hand\">" + nested(100000, true) + "</link>"),
               kBatch, "model/asimo.urdf", "<link name=\"l_hand\">", "nested deeper than 64 levels"});
  r.push_back({"urdf_nested_unclosed_100000", "parsers", urdfEdit("<link name=\"l_hand\"/>", "<link name=\"l_hand\">" + nested(100000, false)),
               kBatch, "model/asimo.urdf", "<link name=\"l_hand\">", "nested deeper than 64 levels"});
  r.push_back({"urdf_nested_across_lines", "parsers",
               urdfEdit("<link name=\"l_hand\"/>", "<link name=\"l_hand\">\n" + nested(70, false) + "\n" + nested(0, true)),
               kBatch, "model/asimo.urdf", "<a><a>", "nested deeper than 64 levels"});
  r.push_back({"urdf_nested_in_target_run", "parsers", urdfEdit("<link name=\"l_hand\"/>", "<link name=\"l_hand\">" + nested(5000, true) + "</link>"),
               kRun, "model/asimo.urdf", "<link name=\"l_hand\">", "nested deeper than 64 levels"});
  r.push_back({"srdf_nested_100000", "parsers",
               [](const Scratch& s) { return s.replace("model/asimo.srdf", "reason=\"Never\"/>", "reason=\"Never\">" + nested(100000, true) + "</disable_collisions>"); },
               kBatch, "model/asimo.srdf", "reason=\"Never\">", "nested deeper than 64 levels"});
  r.push_back({"fit_urdf_nested_100000", "parsers", fitCase("<sphere radius=\"0.1\"/>" + nested(100000, true)), kFit, "two.urdf", "<sphere",
               "nested deeper than 64 levels"});
  r.push_back({"mesh_obj_index_beyond_vertices", "parsers", fitMesh("part.obj", "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\nf 1 2 99\n"), kFit,
               "part.obj", "", "part.obj"});
  r.push_back({"mesh_obj_index_negative_beyond", "parsers", fitMesh("part.obj", "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf -1 -2 -99\n"), kFit,
               "part.obj", "", "part.obj"});
  r.push_back({"mesh_obj_index_zero", "parsers", fitMesh("part.obj", "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 0 1 2\n"), kFit, "part.obj", "",
               "part.obj"});
  r.push_back({"mesh_obj_index_huge", "parsers", fitMesh("part.obj", "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 4294967295\n"), kFit,
               "part.obj", "", "part.obj"});
  r.push_back({"mesh_off_index_beyond_vertices", "parsers", fitMesh("part.off", "OFF\n3 1 0\n0 0 0\n0.1 0 0\n0 0.1 0\n3 0 1 7\n"), kFit,
               "part.off", "", "part.off"});
  r.push_back({"mesh_ply_index_beyond_vertices", "parsers",
               fitMesh("part.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                                   "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n0.1 0 0\n0 0.1 0\n3 0 1 9\n"),
               kFit, "part.ply", "", "part.ply"});
  r.push_back({"mesh_stl_count_beyond_file", "parsers", fitMesh("part.stl", binaryStl({kTri}, 1000000)), kFit, "part.stl", "", "part.stl"});
  r.push_back({"mesh_stl_nan_vertex", "parsers", fitMesh("part.stl", binaryStl({{0, 0, 0, 0.1f, 0, 0, 0, NAN, 0}})), kFit, "part.stl", "",
               "not finite"});
  r.push_back({"mesh_stl_huge_vertex", "parsers", fitMesh("part.stl", binaryStl({{0, 0, 0, 1e30f, 0, 0, 0, 0.1f, 0}})), kFit, "part.stl", "",
               "beyond 1e6 units"});
  r.push_back({"mesh_stl_ascii_inf_vertex", "parsers",
               fitMesh("part.stl", "solid p\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1e39 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid p\n"),
               kFit, "part.stl", "", "part.stl"});
  r.push_back({"mesh_stl_ascii_truncated", "parsers", fitMesh("part.stl", "solid p\nfacet normal 0 0 1\nouter loop\nvertex 0 0"), kFit,
               "part.stl", "", "part.stl"});
  r.push_back({"mesh_dae_garbage", "parsers", fitMesh("part.dae", "<COLLADA><library_geometries><geometry><mesh><source>"), kFit,
               "part.dae", "", "cannot read mesh"});
  r.push_back({"mesh_dae_nested_100000", "parsers", fitMesh("part.dae", "<COLLADA>" + nested(100000, true) + "</COLLADA>"), kFit, "part.dae", "",
               "cannot read mesh"});
  r.push_back({"mesh_unknown_format", "parsers", fitMesh("part.xyz", "just some text\n"), kFit, "part.xyz", "", "cannot read mesh"});
  r.push_back({"mesh_obj_no_faces_no_vertices", "parsers", fitMesh("part.obj", "# nothing here\n"), kFit, "part.obj", "", "part.obj"});
  r.push_back({"mesh_scale_huge", "parsers", fitMesh("part.obj", kObjTetra, "1e30 1e30 1e30"), kFit, "two.urdf", "<mesh",
               "outside [1e-6, 1e3] per axis"});
  r.push_back({"mesh_scale_tiny", "parsers", fitMesh("part.obj", kObjTetra, "1e-30 1e-30 1e-30"), kFit, "two.urdf", "<mesh", "outside [1e-6, 1e3] per axis"});
  r.push_back({"mesh_scale_reach_beyond_100m", "parsers", fitMesh("part.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "500 500 500"), kFit,
               "two.urdf", "<mesh", "beyond 100 m"});
  r.push_back({"mesh_too_many_faces", "parsers",
               [](const Scratch& s) {
                 std::string obj = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\n";
                 obj.reserve(obj.size() + 8 * 1000001);
                 for (int i = 0; i < 1000001; ++i) obj += "f 1 2 3\n";
                 s.write("two.urdf", twoLinkUrdf("<mesh filename=\"part.obj\"/>"));
                 s.write("part.obj", obj);
                 return true;
               },
               kFit, "part.obj", "", "the cap; decimate it"});
  // ---------------- 7. meaning ----------------
  r.push_back({"sidecar_fine_outside_coarse", "meaning",
               sidecarEdit("{type: capsule, p0: [0, 0, -0.01], p1: [0, 0, -0.05], radius: 0.03, name: fingers}",
                           "{type: capsule, p0: [0, 0, -0.01], p1: [0, 0, -0.25], radius: 0.03, name: fingers}"),
               kBatch, "model/asimo.collision.yaml", "p1: [0, 0, -0.25]", "link 'l_hand': l_hand.fine[1] ('fingers') reaches 190.000 mm outside"});
  r.push_back({"sidecar_fine_radius_above_coarse", "meaning", sidecarEdit("radius: 0.10, name: helmet}", "radius: 0.13, name: helmet}"), kBatch,
               "model/asimo.collision.yaml", "radius: 0.13", "link 'head'"});
  r.push_back({"sidecar_fine_sphere_far_away", "meaning", sidecarEdit("center: [0, 0, 0], radius: 0.05, name: elbow}", "center: [2, 0, 0], radius: 0.05, name: elbow}"),
               kRun, "model/asimo.collision.yaml", "center: [2, 0, 0]", "link 'l_forearm'"});
  r.push_back({"sidecar_fine_just_outside", "meaning",
               sidecarEdit("{type: capsule, p0: [0, 0, -0.04], p1: [0, 0, -0.20], radius: 0.045, name: upper_arm}",
                           "{type: capsule, p0: [0, 0, -0.04], p1: [0, 0, -0.20], radius: 0.0502, name: upper_arm}"),
               kBatch, "model/asimo.collision.yaml", "radius: 0.0502", "reaches 0.200 mm outside"});
  r.push_back({"sidecar_radius_1e6", "meaning", sidecarEdit("radius: 0.235", "radius: 1e6"), kBatch, "model/asimo.collision.yaml", "radius: 1e6",
               "torso.coarse.radius beyond 100 m"});
  r.push_back({"sidecar_point_1e6", "meaning", sidecarEdit("p0: [0, -0.05, 0.02]", "p0: [1e6, -0.05, 0.02]"), kBatch, "model/asimo.collision.yaml",
               "p0: [1e6", "pelvis.coarse.p0 lies beyond 100 m"});
  r.push_back({"urdf_sphere_radius_1e6", "meaning", fitCase("<sphere radius=\"1e6\"/>"), kFit, "two.urdf", "<sphere", "radius beyond 100 m"});
  r.push_back({"urdf_cylinder_length_1e9", "meaning", fitCase("<cylinder radius=\"0.1\" length=\"1e9\"/>"), kFit, "two.urdf", "<cylinder",
               "length beyond 100 m"});
  r.push_back({"urdf_box_size_1e7", "meaning", fitCase("<box size=\"1e7 1 1\"/>"), kFit, "two.urdf", "<box", "size beyond 100 m"});
  r.push_back({"effector_on_fixed_root", "meaning", manifestEdit("effectors: [l_hand, r_hand]", "effectors: [world, r_hand]"), kBatch,
               "model/robot.yaml", "effectors: [world", "no joint moves link 'world'"});
  r.push_back({"effector_point_on_fixed_root", "meaning",
               manifestEdit("effectors: [l_hand, r_hand]", "effectors: [l_hand, {name: tip, link: world, xyz: [0, 0, 1]}]"), kBatch,
               "model/robot.yaml", "effectors: [l_hand", "effector 'tip': no joint moves link 'world'"});
  r.push_back({"effector_on_rigid_child_of_root", "meaning",
               [](const Scratch& s) {
                 return s.replace("model/asimo.urdf", "<link name=\"world\"/>",
                                  "<link name=\"world\"/>\n  <link name=\"camera\"/>\n  <joint name=\"camera_mount\" type=\"fixed\">"
                                  "<parent link=\"world\"/><child link=\"camera\"/></joint>") &&
                        s.replace("model/robot.yaml", "effectors: [l_hand, r_hand]", "effectors: [l_hand, camera]");
               },
               kBatch, "model/robot.yaml", "effectors: [l_hand", "no joint moves link 'camera'"});
  r.push_back({"effector_all_joints_locked", "meaning",
               manifestEdit("walking_joints: [base_x, base_y, base_yaw]\n", "movable_joints: [r_shoulder_pitch, r_elbow_pitch]\n"), kBatch,
               "model/robot.yaml", "effectors: [l_hand", "effector 'l_hand': every joint that moves it is locked"});
  r.push_back({"all_pairs_disabled_batch", "meaning", disableAllPairs(), kBatch, "", "", "no link pair to measure"});
  r.push_back({"all_pairs_disabled_run", "meaning", disableAllPairs(), kRun, "target.yaml", "robot: model", "no link pair to measure"});
  r.push_back({"all_pairs_disabled_bench", "meaning", disableAllPairs(), {"bench", "--robot", "MODEL", "--samples", "10", "--json", "DIR/bench.json"},
               "", "", "no link pair to measure"});
  r.push_back({"all_pairs_disabled_compare", "meaning", disableAllPairs(), {"compare-distance", "--robot", "MODEL", "--samples", "10", "--json", "DIR/cmp.json"},
               "", "", "no link pair to measure"});
  r.push_back({"all_pairs_disabled_sidecar", "meaning",
               [](const Scratch& s) {
                 s.write("model/asimo.collision.yaml",
                         "links:\n  pelvis:\n    coarse: {type: sphere, center: [0, 0, 0], radius: 0.1}\n"
                         "  torso:\n    coarse: {type: sphere, center: [0, 0, 0.1], radius: 0.1}\n"
                         "exclude_pairs:\n  - [pelvis, torso]\n");
                 return true;
               },
               kBatch, "", "", "no link pair to measure"});
  r.push_back({"batch_duration_zero", "meaning", nothing(), {"batch", "--robot", "MODEL", "--random", "1", "--duration", "0", "--out", "OUT"}, "",
               "", "--duration: must be in (0, 3600] s"});
  r.push_back({"batch_duration_nan", "meaning", nothing(), {"batch", "--robot", "MODEL", "--random", "1", "--duration", "nan", "--out", "OUT"}, "",
               "", "--duration"});
  r.push_back({"batch_duration_negative_tiny", "meaning", nothing(),
               {"batch", "--robot", "MODEL", "--random", "1", "--duration", "-1e-300", "--out", "OUT"}, "", "", "--duration: must be in (0, 3600] s"});
  r.push_back({"batch_clearance_negative", "meaning", nothing(),
               {"batch", "--robot", "MODEL", "--random", "1", "--clearance", "-0.01", "--out", "OUT"}, "", "", "--clearance: must be in [0, 1] m"});
  r.push_back({"batch_clearance_nan", "meaning", nothing(), {"batch", "--robot", "MODEL", "--random", "1", "--clearance", "nan", "--out", "OUT"},
               "", "", "--clearance"});
  r.push_back({"target_duration_zero", "meaning", targetEdit("duration: 1.0", "duration: 0"), kRun, "target.yaml", "duration: 0", "duration"});
  r.push_back({"target_duration_negative", "meaning", targetEdit("duration: 1.0", "duration: -2"), kRun, "target.yaml", "duration: -2", "duration"});
  r.push_back({"target_random_duration_zero", "meaning", targetEdit("episodes:\n", "random: {n: 1, duration: 0}\nepisodes:\n"), kRun, "target.yaml",
               "random:", "duration"});
  r.push_back({"target_random_clearance_negative", "meaning", targetEdit("episodes:\n", "random: {n: 1, clearance: -0.5}\nepisodes:\n"), kRun,
               "target.yaml", "random:", "clearance"});
  r.push_back({"compare_radius_zero", "meaning", nothing(), {"compare-distance", "--robot", "MODEL", "--radius", "0"}, "", "", "--radius: must be > 0"});
  r.push_back({"compare_radius_negative", "meaning", nothing(), {"compare-distance", "--robot", "MODEL", "--radius", "-1"}, "", "", "--radius: must be > 0"});
  r.push_back({"compare_warning_zone_zero", "meaning", nothing(), {"compare-distance", "--robot", "MODEL", "--warning-zone", "0"}, "", "",
               "--warning-zone: must be in (0, --radius]"});
  r.push_back({"seed_2_pow_64_batch", "meaning", nothing(),
               {"batch", "--robot", "MODEL", "--random", "1", "--seed", "18446744073709551616", "--out", "OUT"}, "", "", "--seed"});
  r.push_back({"seed_1e30_batch", "meaning", nothing(), {"batch", "--robot", "MODEL", "--random", "1", "--seed", "1e30", "--out", "OUT"}, "", "",
               "--seed"});
  r.push_back({"seed_fraction_batch", "meaning", nothing(), {"batch", "--robot", "MODEL", "--random", "1", "--seed", "1.5", "--out", "OUT"}, "", "",
               "--seed"});
  r.push_back({"seed_negative_compare", "meaning", nothing(), {"compare-distance", "--robot", "MODEL", "--seed", "-1"}, "", "", "--seed"});
  r.push_back({"seed_2_pow_64_compare", "meaning", nothing(), {"compare-distance", "--robot", "MODEL", "--seed", "18446744073709551616"}, "", "",
               "--seed"});
  r.push_back({"seed_negative_bench", "meaning", nothing(), {"bench", "--robot", "MODEL", "--seed", "-1"}, "", "", "--seed"});
  r.push_back({"seed_1e30_bench", "meaning", nothing(), {"bench", "--robot", "MODEL", "--seed", "1e30"}, "", "", "--seed"});
  r.push_back({"target_seed_2_pow_64", "meaning", targetEdit("episodes:\n", "random: {n: 1, seed: 18446744073709551616}\nepisodes:\n"), kRun,
               "target.yaml", "random:", "random.seed"});
  r.push_back({"target_seed_negative", "meaning", targetEdit("episodes:\n", "random: {n: 1, seed: -1}\nepisodes:\n"), kRun, "target.yaml", "random:",
               "random.seed: must be >= 0"});
  r.push_back({"target_seed_1e30", "meaning", targetEdit("episodes:\n", "random: {n: 1, seed: 1e30}\nepisodes:\n"), kRun, "target.yaml", "random:",
               "random.seed"});
  // ---------------- 9. messages ----------------
  r.push_back({"urdf_truncated_our_words", "messages", [](const Scratch& s) {
                 std::string t = s.text("model/asimo.urdf");
                 s.write("model/asimo.urdf", t.substr(0, t.find("<joint name=\"l_wrist_yaw\"") + 12));
                 return true;
               },
               kBatch, "model/asimo.urdf", "", "malformed XML"});
  r.push_back({"urdf_not_xml_our_words", "messages", [](const Scratch& s) { s.write("model/asimo.urdf", "hello\n"); return true; }, kBatch,
               "model/asimo.urdf", "", "not a URDF: no <robot> element"});
  r.push_back({"urdf_number_our_words", "messages", urdfEdit("<origin xyz=\"0 0 -0.23\" rpy=\"0 0 0\"/>", "<origin xyz=\"0 0 -1e999\" rpy=\"0 0 0\"/>"),
               kBatch, "model/asimo.urdf", "-1e999", "'-1e999' is not a finite number"});
  r.push_back({"srdf_truncated_our_words", "messages", [](const Scratch& s) {
                 s.write("model/asimo.srdf", std::string(kSrdf).substr(0, 70));
                 return true;
               },
               kBatch, "model/asimo.srdf", "", "malformed XML: "});
  r.push_back({"srdf_attribute_unquoted", "messages",
               [](const Scratch& s) { return s.replace("model/asimo.srdf", "link1=\"l_hand\"", "link1=l_hand"); }, kBatch, "model/asimo.srdf",
               "link1=l_hand", "malformed XML: "});
  r.push_back({"fit_urdf_mismatched_tag", "messages", fitCase("<sphere radius=\"0.1\"></cylinder>"), kFit, "two.urdf", "", "malformed XML"});
  r.push_back({"manifest_unknown_alias", "messages", manifestEdit("name: asimo", "name: *nothing"), kBatch, "model/robot.yaml", "", "robot.yaml"});
  r.push_back({"sidecar_tab_indent", "messages", sidecarEdit("  pelvis:\n", "\tpelvis:\n"), kBatch, "model/asimo.collision.yaml", "", "YAML"});
  r.push_back({"target_unknown_alias", "messages", targetEdit("name: a", "name: *a"), kRun, "target.yaml", "", "target.yaml"});
  r.push_back({"mujoco_inertia_triangle", "messages",
               urdfEdit("<link name=\"l_hand\"/>",
                        "<link name=\"l_hand\"><inertial><mass value=\"1\"/><inertia ixx=\"0.001\" ixy=\"0\" ixz=\"0\" iyy=\"0.001\" iyz=\"0\" "
                        "izz=\"1\"/></inertial></link>"),
               {"run", "TARGET", "--sim", "mujoco", "--out", "OUT"}, "model", "", "link 'l_hand': its mass or inertia cannot be simulated"});
  r.push_back({"mujoco_mass_tiny", "messages",
               urdfEdit("<link name=\"r_hand\"/>",
                        "<link name=\"r_hand\"><inertial><mass value=\"1e-9\"/><inertia ixx=\"1e-15\" ixy=\"0\" ixz=\"0\" iyy=\"1e-15\" "
                        "iyz=\"0\" izz=\"1e-15\"/></inertial></link>"),
               {"run", "TARGET", "--sim", "mujoco", "--out", "OUT"}, "model", "", "link 'r_hand': its mass or inertia cannot be simulated"});
  return r;
}

class ParserCatalogue : public ::testing::TestWithParam<Row> {};

TEST_P(ParserCatalogue, ExitTwoOneLineOurWordsNothingWrittenInputUnchanged) {
  const Row& c = GetParam();
  Scratch s;
  ASSERT_TRUE(c.setup(s)) << "the row does not match the base files";
  const auto before = s.snapshot();
  std::vector<std::string> args;
  for (const auto& a : c.args) args.push_back(s.subst(a));
  const Result r = s.sca(args);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "not one line: " << r.err;
  EXPECT_NE(r.err.find(c.problem), std::string::npos) << "expected '" << c.problem << "' in: " << r.err;
  for (const char* w : kLibraryWording) EXPECT_EQ(r.err.find(w), std::string::npos) << "library wording '" << w << "' in: " << r.err;
  if (*c.blamed) {
    const fs::path blamed = s.path(c.blamed);
    if (*c.at) {
      const int line = lineOf(readText(blamed), c.at);
      ASSERT_GT(line, 0) << "'at' not in the broken file";
      const std::string where = blamed.string() + ":" + std::to_string(line) + ":";
      EXPECT_NE(r.err.find(where), std::string::npos) << "expected " << where << " in: " << r.err;
    } else {
      EXPECT_NE(r.err.find(blamed.string()), std::string::npos) << "expected the file " << blamed << " in: " << r.err;
    }
  }
  EXPECT_EQ(s.snapshot(), before) << "a file was written, removed or changed";
}

INSTANTIATE_TEST_SUITE_P(Rows, ParserCatalogue, ::testing::ValuesIn(rows()),
                         [](const ::testing::TestParamInfo<Row>& i) { return std::string(i.param.name); });

TEST(ParserCatalogueSize, AtLeastSixtyRowsOverTheThreeCategories) {
  const auto all = rows();
  EXPECT_GE(all.size(), 60u);
  for (const char* cat : {"parsers", "meaning", "messages"}) {
    const auto n = std::count_if(all.begin(), all.end(), [&](const Row& r) { return std::string(r.category) == cat; });
    EXPECT_GE(n, 8) << cat;
  }
}

// ---- documented behaviour where sca accepts ----

// The bound on a 10 MB mesh is 1 GB of resident memory; AddressSanitizer's
// shadow memory and quarantine roughly triple any process's footprint.
#if defined(__SANITIZE_ADDRESS__)
constexpr long kPeakRssLimitMb = 3072;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr long kPeakRssLimitMb = 3072;
#else
constexpr long kPeakRssLimitMb = 1024;
#endif
#else
constexpr long kPeakRssLimitMb = 1024;
#endif

/// Peak resident memory of the children waited for so far [MB].
long childPeakRssMb() {
  struct rusage u {};
  getrusage(RUSAGE_CHILDREN, &u);
  return u.ru_maxrss / 1024;  // Linux: kilobytes
}

TEST(ParserCatalogueAccepted, TenMegabyteBinaryStlFitsInBoundedMemory) {
  Scratch s;
  // 200000 distinct triangles on a 0.3 m sphere-ish shell: a 10 MB binary STL.
  std::vector<std::array<float, 9>> tris;
  tris.reserve(200000);
  for (int i = 0; i < 200000; ++i) {
    const float a = 0.0001f * static_cast<float>(i), z = 0.3f * std::sin(0.37f * static_cast<float>(i));
    tris.push_back({0.3f * std::cos(a), 0.3f * std::sin(a), z, 0.3f * std::cos(a + 0.01f), 0.3f * std::sin(a + 0.01f), z,
                    0.3f * std::cos(a), 0.3f * std::sin(a), z + 0.01f});
  }
  s.write("two.urdf", twoLinkUrdf("<mesh filename=\"part.stl\"/>"));
  s.write("part.stl", binaryStl(tris));
  ASSERT_GE(fs::file_size(s.path("part.stl")), 10'000'000u);
  const Result r = s.sca({"fit", s.path("two.urdf").string(), "-o", s.path("two.collision.yaml").string()});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(s.path("two.collision.yaml")));
  EXPECT_LT(childPeakRssMb(), kPeakRssLimitMb) << "peak RSS of sca fit on a 10 MB STL";
}

TEST(ParserCatalogueAccepted, TenMegabyteObjOfDegenerateFacesFitsInBoundedMemory) {
  Scratch s;
  std::string obj = kObjTetra;
  while (obj.size() < 10'000'000) obj += "f 1 2 3 4 1 2 3 4 1 2 3 4 1 2 3 4 1 2 3 4 1 2 3 4\n";  // polygons, triangulated by assimp
  s.write("two.urdf", twoLinkUrdf("<mesh filename=\"part.obj\"/>"));
  s.write("part.obj", obj);
  const Result r = s.sca({"fit", s.path("two.urdf").string(), "-o", s.path("two.collision.yaml").string()});
  // Accepted or refused at the cap: either way one answer, bounded memory.
  if (r.code != 0) {
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("the cap; decimate it"), std::string::npos) << r.err;
  }
  EXPECT_LT(childPeakRssMb(), kPeakRssLimitMb) << "peak RSS of sca fit on a 10 MB OBJ";
}

TEST(ParserCatalogueAccepted, NestingUpToTheBoundLoads) {
  Scratch s;
  // robot > link > 62 more = 64 levels: the deepest accepted.
  ASSERT_TRUE(s.replace("model/asimo.urdf", "<link name=\"l_hand\"/>", "<link name=\"l_hand\">" + nested(62, true) + "</link>"));
  const Result r = s.sca({"model", s.subst("MODEL")});
  EXPECT_EQ(r.code, 0) << r.err;
}

TEST(ParserCatalogueAccepted, AxisWhoseNormOverflowsIsItsDirection) {
  Scratch s;
  // l_elbow_pitch's axis (0 1 0) -> (0 1e308 1e308): the direction (0, 1, 1) / sqrt(2), as if written so.
  const std::string original = s.text("model/asimo.urdf");
  auto traceWithElbowAxis = [&](const std::string& axis) {
    std::string t = original;
    const std::string elbow = "<origin xyz=\"0 0 -0.23\" rpy=\"0 0 0\"/>\n    <axis xyz=\"0 1 0\"/>";
    const auto at = t.find(elbow);
    if (at == std::string::npos) return std::string("no elbow");
    t.replace(at, elbow.size(), "<origin xyz=\"0 0 -0.23\" rpy=\"0 0 0\"/>\n    <axis xyz=\"" + axis + "\"/>");
    s.write("model/asimo.urdf", t);
    fs::remove_all(s.path("out"));
    const Result r = s.sca({"run", s.subst("TARGET"), "--out", s.subst("OUT")});
    if (r.code != 0 && r.code != 1) return "failed: " + r.err;
    return s.text("out/trace.csv");
  };
  const std::string huge = traceWithElbowAxis("0 1e308 1e308"), unit = traceWithElbowAxis("0 1 1"),
                    plain = traceWithElbowAxis("0 1 0");
  EXPECT_EQ(huge.rfind("t,", 0), 0u) << huge;
  EXPECT_EQ(huge, unit);
  EXPECT_NE(huge, plain) << "the elbow axis must matter in this episode";
}

TEST(ParserCatalogueAccepted, HostileMeshesAreNotReadByRunOrModel) {
  // run and model read the URDF's kinematics and the sidecar, never its meshes:
  // a model whose URDF names a mesh with bad indices runs as without it.
  Scratch s;
  ASSERT_TRUE(s.replace("model/asimo.urdf", "<link name=\"l_hand\"/>",
                        "<link name=\"l_hand\"><collision><geometry><mesh filename=\"bad.obj\"/></geometry></collision></link>"));
  s.write("model/bad.obj", "v 0 0 0\nf 1 2 99\n");
  EXPECT_EQ(s.sca({"model", s.subst("MODEL")}).code, 0);
  const Result r = s.sca({"run", s.subst("TARGET"), "--out", s.subst("OUT")});
  EXPECT_TRUE(r.code == 0 || r.code == 1) << r.err;
}

TEST(ParserCatalogueAccepted, MujocoRunLeavesNoLogInTheCurrentFolder) {
  Scratch s;
  // A hand of 1000 t on 100 N m servos: the simulation warns (the run's
  // nan_count counts it), and MuJoCo's default handler would append the
  // warning to MUJOCO_LOG.TXT in the current folder.
  ASSERT_TRUE(s.replace("model/asimo.urdf", "<link name=\"l_hand\"/>",
                        "<link name=\"l_hand\"><inertial><mass value=\"1e6\"/><inertia ixx=\"1e6\" ixy=\"0\" ixz=\"0\" "
                        "iyy=\"1e6\" iyz=\"0\" izz=\"1e6\"/></inertial></link>"));
  const fs::path cwd = s.path("cwd");
  fs::create_directories(cwd);
  const std::string cmd = "cd " + sca::testing::shellQuote(cwd.string()) + " && " + sca::testing::shellQuote(SCA_BINARY) + " run " +
                          sca::testing::shellQuote(s.subst("TARGET")) + " --sim mujoco --out " + sca::testing::shellQuote(s.subst("OUT")) +
                          " > /dev/null 2> " + sca::testing::shellQuote(s.path("err.txt").string());
  const int status = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(status)) << cmd;
  EXPECT_TRUE(fs::is_empty(cwd)) << "sca wrote into the current folder: " << fs::directory_iterator(cwd)->path();
  EXPECT_TRUE(fs::exists(s.path("out/summary.json"))) << s.text("err.txt");
}

}  // namespace
