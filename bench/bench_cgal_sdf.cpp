// bench_cgal_sdf MESH.off [repeats]
//
// Times CGAL's shape diameter function (CGAL::sdf_values, Shapira et al. 2008) on one mesh so
// that meshseg's Embree implementation can be compared with it on the same machine. Standalone
// on purpose: it links CGAL only, not meshseg_core, so the two timings share no code.
//
// Parameters are CGAL's defaults (25 rays, cone 2pi/3, postprocessing on), which is what a user
// of CGAL would get. Prints, one per line:
//   cgal_sdf_faces N
//   cgal_sdf_seconds_run I S          (one line per repeat)
//   cgal_sdf_seconds_median S         (the line bench scripts parse)
// Exit status 0 on success, 1 on usage error, 2 when the mesh cannot be read, 3 on a CGAL failure.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>
#include <CGAL/mesh_segmentation.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using FaceDescriptor = boost::graph_traits<SurfaceMesh>::face_descriptor;

double median_of(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || argc > 3) {
    std::cerr << "usage: " << argv[0] << " MESH.off [repeats]\n";
    return 1;
  }
  const std::string path = argv[1];
  int repeats = 3;
  if (argc == 3) {
    char* end = nullptr;
    const long parsed = std::strtol(argv[2], &end, 10);
    if (end == argv[2] || *end != '\0' || parsed < 1 || parsed > 1000) {
      std::cerr << "repeats must be an integer in [1, 1000], got '" << argv[2] << "'\n";
      return 1;
    }
    repeats = static_cast<int>(parsed);
  }

  SurfaceMesh mesh;
  if (!CGAL::IO::read_polygon_mesh(path, mesh) || mesh.is_empty() ||
      !CGAL::is_triangle_mesh(mesh)) {
    std::cerr << "cannot read a triangle mesh from " << path << "\n";
    return 2;
  }
  std::cout << "cgal_sdf_faces " << mesh.number_of_faces() << "\n";

  try {
    auto sdf_map = mesh.add_property_map<FaceDescriptor, double>("f:sdf", 0.0).first;
    std::vector<double> seconds;
    for (int run = 0; run < repeats; ++run) {
      const auto start = std::chrono::steady_clock::now();
      // Default cone (2pi/3), 25 rays, postprocess = true: CGAL's documented defaults.
      CGAL::sdf_values(mesh, sdf_map);
      const auto stop = std::chrono::steady_clock::now();
      seconds.push_back(std::chrono::duration<double>(stop - start).count());
      std::cout << "cgal_sdf_seconds_run " << run << " " << seconds.back() << "\n";
    }
    std::cout << "cgal_sdf_seconds_median " << median_of(seconds) << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "CGAL::sdf_values failed: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
