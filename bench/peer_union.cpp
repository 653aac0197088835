// The peer of `skelmorph convolve` as a user would write it with OpenVDB alone, a whole
// process for bench/bench_process.cpp: read an .xyz polyline, rasterise a sphere of radius r
// every voxel along it (tools::ParticlesToLevelSet, half width 3 voxels), write the level set
// to a .vdb (OpenVDB's default compression) and, with a mesh path, mesh it
// (tools::volumeToMesh, quads split in two) and write a plain OBJ (v and f lines).
//
//   skelmorph_peer_union CURVE.xyz RADIUS VOXEL OUT.vdb [OUT.obj]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <openvdb/openvdb.h>
#include <openvdb/tools/ParticlesToLevelSet.h>
#include <openvdb/tools/VolumeToMesh.h>

namespace {

struct Spheres {
  using PosType = openvdb::Vec3R;
  std::vector<openvdb::Vec3R> centers;
  double radius = 0;
  std::size_t size() const { return centers.size(); }
  void getPos(std::size_t n, openvdb::Vec3R& p) const { p = centers[n]; }
  void getPosRad(std::size_t n, openvdb::Vec3R& p, openvdb::Real& r) const {
    p = centers[n];
    r = radius;
  }
};

std::vector<openvdb::Vec3R> readXyz(const char* path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(std::string("cannot read ") + path);
  std::vector<openvdb::Vec3R> p;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    double x, y, z;
    if (s >> x >> y >> z) p.emplace_back(x, y, z);
  }
  return p;
}

// Centres at most a voxel apart along every segment.
Spheres spheresAlong(const std::vector<openvdb::Vec3R>& p, double radius, double h) {
  Spheres s;
  s.radius = radius;
  for (std::size_t i = 0; i + 1 < p.size(); ++i) {
    const int n = std::max(1, int(std::ceil((p[i + 1] - p[i]).length() / h)));
    for (int k = 0; k < n; ++k)
      s.centers.push_back(p[i] + (p[i + 1] - p[i]) * (double(k) / n));
  }
  s.centers.push_back(p.back());
  return s;
}

void writeObj(const char* path, const std::vector<openvdb::Vec3s>& points,
              const std::vector<openvdb::Vec3I>& triangles,
              const std::vector<openvdb::Vec4I>& quads) {
  std::FILE* f = std::fopen(path, "w");
  if (!f) throw std::runtime_error(std::string("cannot write ") + path);
  for (const openvdb::Vec3s& v : points)
    std::fprintf(f, "v %.9g %.9g %.9g\n", v.x(), v.y(), v.z());
  for (const openvdb::Vec3I& t : triangles)
    std::fprintf(f, "f %u %u %u\n", t[0] + 1, t[2] + 1, t[1] + 1);
  for (const openvdb::Vec4I& q : quads) {
    std::fprintf(f, "f %u %u %u\n", q[0] + 1, q[2] + 1, q[1] + 1);
    std::fprintf(f, "f %u %u %u\n", q[0] + 1, q[3] + 1, q[2] + 1);
  }
  if (std::fclose(f) != 0) throw std::runtime_error(std::string("cannot write ") + path);
}

}  // namespace

int main(int argc, char** argv) {
  // --version: start and exit (BM_ProcessStartup: what loading OpenVDB costs a process).
  if (argc == 2 && std::string(argv[1]) == "--version") {
    std::cout << "skelmorph_peer_union (OpenVDB " << openvdb::getLibraryAbiVersionString() << ")\n";
    return 0;
  }
  if (argc != 5 && argc != 6) {
    std::cerr << "usage: skelmorph_peer_union CURVE.xyz RADIUS VOXEL OUT.vdb [OUT.obj]\n";
    return 2;
  }
  try {
    const double radius = std::atof(argv[2]), h = std::atof(argv[3]);
    const std::vector<openvdb::Vec3R> p = readXyz(argv[1]);
    if (p.size() < 2 || !(radius > 0) || !(h > 0)) throw std::runtime_error("bad input");
    openvdb::initialize();
    const Spheres spheres = spheresAlong(p, radius, h);
    openvdb::FloatGrid::Ptr grid = openvdb::createLevelSet<openvdb::FloatGrid>(h, 3.0);
    openvdb::tools::ParticlesToLevelSet<openvdb::FloatGrid> raster(*grid);
    raster.rasterizeSpheres(spheres, radius);
    raster.finalize(true);
    grid->setName("surface");
    openvdb::io::File file(argv[4]);
    file.write({grid});
    file.close();
    if (argc == 6) {
      std::vector<openvdb::Vec3s> points;
      std::vector<openvdb::Vec3I> triangles;
      std::vector<openvdb::Vec4I> quads;
      openvdb::tools::volumeToMesh(*grid, points, triangles, quads, 0.0, 0.0);
      writeObj(argv[5], points, triangles, quads);
    }
  } catch (const std::exception& e) {
    std::cerr << "skelmorph_peer_union: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
