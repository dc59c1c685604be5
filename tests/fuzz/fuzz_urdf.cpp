// libFuzzer harness: URDF text -> KinematicModel (control::parseUrdf: the
// tolerant line scanner, the nesting pre-scan, urdfdom, and our tree builder),
// then, for a URDF that parses, its collision geometry
// (modeling::readUrdfGeometry: tinyxml2 and assimp on the meshes it names).
// The harness writes a few small meshes next to the fuzzed URDF once per
// process, so <mesh filename="..."/> in an input can point at them: ok.stl
// (a tetrahedron, binary), ok.obj, ascii.stl, badindex.obj (a face naming a
// vertex that does not exist), empty.stl, garbage.dae. Contract: a ModelError
// or GeometryError with a one-line message, or a model whose tree is
// consistent.
#include "fuzz_util.hpp"

#include <sca/control/kinematic_model.hpp>
#include <sca/modeling/urdf_geometry.hpp>

#include <cstring>

namespace {

void writeFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string binaryStl() {
  const float v[4][3] = {{0, 0, 0}, {0.1f, 0, 0}, {0, 0.1f, 0}, {0, 0, 0.1f}};
  const int tri[4][3] = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
  std::string s(80, '\0');
  const std::uint32_t n = 4;
  s.append(reinterpret_cast<const char*>(&n), 4);
  for (int t = 0; t < 4; ++t) {
    const float normal[3] = {0, 0, 0};
    s.append(reinterpret_cast<const char*>(normal), 12);
    for (int k = 0; k < 3; ++k) s.append(reinterpret_cast<const char*>(v[tri[t][k]]), 12);
    s.append(2, '\0');
  }
  return s;
}

/// The meshes an input may reference, written once.
const std::string& meshDir() {
  static const std::string dir = [] {
    const std::string d = sca::fuzz::scratchDir();
    writeFile(d + "/ok.stl", binaryStl());
    writeFile(d + "/ok.obj", "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n");
    writeFile(d + "/ascii.stl",
              "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 0.1 0 0\nvertex 0 0.1 0\nendloop\n"
              "endfacet\nendsolid t\n");
    writeFile(d + "/badindex.obj", "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\nf 1 2 99999\n");
    writeFile(d + "/empty.stl", "");
    writeFile(d + "/garbage.dae", "<COLLADA><library_geometries><geometry><mesh>");
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  sca::control::KinematicModel m;
  try {
    m = sca::control::parseUrdf(xml, "fuzz.urdf");
    // Invariants the rest of sca relies on (kinematic_model.hpp).
    const int n = static_cast<int>(m.link_names.size());
    if (n < 1 || static_cast<int>(m.parent_link.size()) != n || m.q_lower.size() != m.nq) __builtin_trap();
    for (int l = 0; l < n; ++l) {
      const int p = m.parent_link[static_cast<std::size_t>(l)];
      if (p >= l || (p < 0 && l != m.root_link)) __builtin_trap();  // parents before children
    }
  } catch (const sca::control::ModelError& e) {
    sca::fuzz::checkMessage(e.what());
    return 0;
  }
  // Device and proc paths are read forever; only the harness's own meshes are of interest.
  if (xml.find("/dev") != std::string::npos || xml.find("/proc") != std::string::npos) return 0;
  const std::string path = meshDir() + "/fuzz.urdf";
  writeFile(path, xml);
  try {
    (void)sca::modeling::readUrdfGeometry(path, m, sca::modeling::GeometryOptions{});
  } catch (const sca::modeling::GeometryError& e) {
    sca::fuzz::checkMessage(e.what());
  }
  return 0;
}
