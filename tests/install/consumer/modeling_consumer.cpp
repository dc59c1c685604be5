// Links sca::modeling (find_package(sca COMPONENTS modeling)): the offline
// modelling tools, assimp included.
#include <sca/modeling/urdf_geometry.hpp>

#include <cmath>
#include <iostream>

int main() {
  // COLLADA Y up -> Z up: (x, y, z) -> (x, -z, y), so +y becomes +z.
  const Eigen::Vector3d z = sca::modeling::upAxisToZ("Y_UP") * Eigen::Vector3d::UnitY();
  if ((z - Eigen::Vector3d::UnitZ()).norm() > 1e-12) return 1;
  // assimp itself: a missing mesh file is an error naming the file.
  try {
    sca::modeling::loadMeshVertices("/nonexistent/mesh.stl");
    return 2;
  } catch (const sca::modeling::GeometryError& e) {
    if (std::string(e.what()).find("/nonexistent/mesh.stl") == std::string::npos) return 3;
  }
  std::cout << "modeling ok\n";
  return 0;
}
