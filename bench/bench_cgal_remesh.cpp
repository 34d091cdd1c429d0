// bench_cgal_remesh IN.off OUT.off OUT.map FACE_FACTOR [iterations]
//
// Isotropic remeshing (CGAL::Polygon_mesh_processing::isotropic_remeshing) of a triangle mesh to
// about FACE_FACTOR x its face count, for bench/run_resolution_quality.py: writes the new mesh
// (OUT.off) and, per new face, the index of the input face that holds the point of the input
// surface closest to the new face's centroid (OUT.map, one index per line, AABB tree), so face
// labels can be carried to the new faces. Standalone: links CGAL only, not meshseg_core.
//
// The target edge length is that of equilateral triangles tiling the input's area with
// FACE_FACTOR x its faces; when the result misses that count by more than 10%, the length is
// corrected once (by the square root of the ratio) and the input remeshed again.
// Prints, one per line: input_faces N, input_border_edges N, target_edge_length L, faces N,
// border_edges N, non_manifold_vertices N, components N, seconds S.
// Exit status 0 on success, 1 on usage error, 2 when the mesh cannot be read, 3 on a CGAL
// failure, 4 when a file cannot be written.

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>
#include <CGAL/IO/OFF.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace {

namespace PMP = CGAL::Polygon_mesh_processing;
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using SurfaceMesh = CGAL::Surface_mesh<Point>;
using Face = boost::graph_traits<SurfaceMesh>::face_descriptor;
using TriangleIterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriangleIterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

std::size_t border_edges(const SurfaceMesh& mesh) {
  std::size_t n = 0;
  for (auto e : mesh.edges())
    if (mesh.is_border(e)) ++n;
  return n;
}

std::size_t non_manifold_vertices(const SurfaceMesh& mesh) {
  std::vector<boost::graph_traits<SurfaceMesh>::halfedge_descriptor> out;
  PMP::non_manifold_vertices(mesh, std::back_inserter(out));
  return out.size();
}

SurfaceMesh remeshed(const SurfaceMesh& input, double edge_length, int iterations) {
  SurfaceMesh mesh = input;
  PMP::isotropic_remeshing(faces(mesh), edge_length, mesh,
                           CGAL::parameters::number_of_iterations(iterations));
  mesh.collect_garbage();
  return mesh;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5 || argc > 6) {
    std::cerr << "usage: " << argv[0] << " IN.off OUT.off OUT.map FACE_FACTOR [iterations]\n";
    return 1;
  }
  const double factor = std::strtod(argv[4], nullptr);
  const int iterations = argc == 6 ? std::atoi(argv[5]) : 5;
  if (!(factor > 0.0) || factor > 1000.0 || iterations < 1 || iterations > 100) {
    std::cerr << "FACE_FACTOR must be in (0, 1000] and iterations in [1, 100]\n";
    return 1;
  }

  // Read as a soup first: the face order of the file is what the labels refer to.
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
  if (!CGAL::IO::read_OFF(argv[1], points, polygons) || polygons.empty()) {
    std::cerr << "cannot read " << argv[1] << "\n";
    return 2;
  }
  std::vector<Triangle> triangles;
  triangles.reserve(polygons.size());
  for (const auto& p : polygons) {
    if (p.size() != 3) {
      std::cerr << argv[1] << ": not a triangle mesh\n";
      return 2;
    }
    triangles.emplace_back(points[p[0]], points[p[1]], points[p[2]]);
  }

  try {
    const auto start = std::chrono::steady_clock::now();
    SurfaceMesh input;
    std::vector<std::vector<std::size_t>> soup = polygons;
    std::vector<Point> soup_points = points;
    if (!PMP::is_polygon_soup_a_polygon_mesh(soup)) {
      PMP::repair_polygon_soup(soup_points, soup);
      PMP::orient_polygon_soup(soup_points, soup);
    }
    PMP::polygon_soup_to_polygon_mesh(soup_points, soup, input);
    std::cout << "input_faces " << polygons.size() << "\n";
    std::cout << "input_border_edges " << border_edges(input) << "\n";

    const double area = PMP::area(input);
    const double target_faces = factor * static_cast<double>(polygons.size());
    double length = std::sqrt(4.0 * area / (std::sqrt(3.0) * target_faces));
    SurfaceMesh mesh = remeshed(input, length, iterations);
    const double ratio = static_cast<double>(mesh.number_of_faces()) / target_faces;
    if (ratio < 0.9 || ratio > 1.1) {
      length *= std::sqrt(ratio);
      mesh = remeshed(input, length, iterations);
    }
    std::cout << "target_edge_length " << length << "\n";

    Tree tree(triangles.cbegin(), triangles.cend());
    tree.accelerate_distance_queries();
    std::ofstream map(argv[3]);
    for (Face f : mesh.faces()) {
      std::array<Point, 3> corner;
      int i = 0;
      for (auto v : vertices_around_face(mesh.halfedge(f), mesh)) corner[i++] = mesh.point(v);
      const Point centroid = CGAL::centroid(corner[0], corner[1], corner[2]);
      map << (tree.closest_point_and_primitive(centroid).second - triangles.cbegin()) << "\n";
    }
    std::ofstream off(argv[2]);
    off.precision(17);
    if (!CGAL::IO::write_OFF(off, mesh) || !map) {
      std::cerr << "cannot write " << argv[2] << " or " << argv[3] << "\n";
      return 4;
    }
    const auto stop = std::chrono::steady_clock::now();
    auto component = mesh.add_property_map<Face, std::size_t>("f:component", 0).first;
    std::cout << "faces " << mesh.number_of_faces() << "\n";
    std::cout << "border_edges " << border_edges(mesh) << "\n";
    std::cout << "non_manifold_vertices " << non_manifold_vertices(mesh) << "\n";
    std::cout << "components " << PMP::connected_components(mesh, component) << "\n";
    std::cout << "seconds " << std::chrono::duration<double>(stop - start).count() << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "CGAL remeshing failed: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
