// Sweeps a circle of SIDES sides along a helix of POINTS points, flat caps, and writes it.
// Usage: tube_consumer OUT.obj POINTS SIDES; prints "vertices V triangles T" and exits 1 when
// the mesh does not have the counts skin::tubeSize promises or is not a closed surface.
#include <cstdio>
#include <cstdlib>
#include <exception>

#include <skelmorph/morph/shapes.h>
#include <skelmorph/skin/mesh_io.h>
#include <skelmorph/skin/tube.h>

using namespace skelmorph;

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: tube_consumer OUT.obj POINTS SIDES\n");
    return 2;
  }
  try {
    const int points = std::atoi(argv[2]), sides = std::atoi(argv[3]);
    morph::Curve helix;
    helix.points = morph::helixCurve(1.0, 0.5, 2.0, points);  // frames: RPAF, from buildTube
    skin::TubeOptions options;
    options.profile = skin::Profile::circle(sides);
    options.radius = morph::ScalarField::constant(0.1);
    options.caps = skin::Caps::Flat;
    const skin::Mesh mesh = skin::buildTube(helix, options);
    const skin::TubeSize size = skin::tubeSize(helix.points.size(), options);
    const skin::Topology topology = skin::topology(mesh);
    std::printf("vertices %zu triangles %zu\n", mesh.vertexCount(), mesh.triangleCount());
    if (mesh.vertexCount() != size.vertices || mesh.triangleCount() != size.triangles) {
      std::fprintf(stderr, "tubeSize says %zu vertices %zu triangles\n", size.vertices,
                   size.triangles);
      return 1;
    }
    if (!topology.closedOrientedManifold() || topology.euler() != 2) {
      std::fprintf(stderr, "the capped tube is not a closed oriented sphere (euler %ld)\n",
                   topology.euler());
      return 1;
    }
    skin::writeMesh(argv[1], mesh);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tube_consumer: %s\n", e.what());
    return 1;
  }
  return 0;
}
