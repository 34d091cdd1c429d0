#pragma once
/// \file procedural_meshes.h
/// \brief Procedural triangle meshes with known geometry for the native tests.
///
/// Every closed mesh here is a consistently oriented 2-manifold with counter-clockwise faces
/// seen from outside, so its face normals point outward and `signed_volume` is positive.
/// Vertices are shared (welded) between faces, so `meshseg::Mesh::from_arrays` accepts every
/// mesh as is. All functions are inline and header-only; combine them with `merged`,
/// `transformed` and `translated` to build multi-component or moved test inputs.

#include "meshseg/mesh.h"

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <stdexcept>
#include <tuple>
#include <utility>
#include <vector>

namespace meshseg {
namespace test {

/// A triangle mesh as the arrays `Mesh::from_arrays` takes.
struct TriangleMesh {
  MatrixX3d V;  ///< #V by 3 positions
  MatrixX3i F;  ///< #F by 3 vertex indices, counter-clockwise seen from outside
};

namespace detail {

constexpr double kPi = 3.14159265358979323846;

/// Builds a TriangleMesh from growing vertex and face lists.
class MeshBuilder {
 public:
  int add_vertex(const Eigen::Vector3d& p) {
    vertices_.push_back(p);
    return static_cast<int>(vertices_.size()) - 1;
  }
  void add_triangle(int a, int b, int c) { faces_.push_back({a, b, c}); }
  /// Quad a, b, c, d in counter-clockwise order, split along the diagonal a-c.
  void add_quad(int a, int b, int c, int d) {
    add_triangle(a, b, c);
    add_triangle(a, c, d);
  }
  const Eigen::Vector3d& vertex(int i) const { return vertices_[i]; }
  int num_vertices() const { return static_cast<int>(vertices_.size()); }

  TriangleMesh build() const {
    TriangleMesh m;
    m.V.resize(static_cast<Eigen::Index>(vertices_.size()), 3);
    for (std::size_t i = 0; i < vertices_.size(); ++i)
      m.V.row(static_cast<Eigen::Index>(i)) = vertices_[i].transpose();
    m.F.resize(static_cast<Eigen::Index>(faces_.size()), 3);
    for (std::size_t f = 0; f < faces_.size(); ++f)
      for (int k = 0; k < 3; ++k) m.F(static_cast<Eigen::Index>(f), k) = faces_[f][k];
    return m;
  }

 private:
  std::vector<Eigen::Vector3d> vertices_;
  std::vector<std::array<std::int32_t, 3>> faces_;
};

}  // namespace detail

/// Sum of signed tetrahedron volumes against the origin: the enclosed volume of a closed mesh,
/// positive when its faces are oriented outward.
inline double signed_volume(const TriangleMesh& m) {
  double six_volume = 0.0;
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    six_volume += a.dot(b.cross(c));
  }
  return six_volume / 6.0;
}

/// Both meshes in one, as two connected components (b's indices shifted past a's vertices).
inline TriangleMesh merged(const TriangleMesh& a, const TriangleMesh& b) {
  TriangleMesh m;
  m.V.resize(a.V.rows() + b.V.rows(), 3);
  m.V << a.V, b.V;
  m.F.resize(a.F.rows() + b.F.rows(), 3);
  m.F << a.F, (b.F.array() + static_cast<std::int32_t>(a.V.rows())).matrix();
  return m;
}

/// p -> scale * rotation * p + translation for every vertex (faces unchanged).
inline TriangleMesh transformed(const TriangleMesh& m, double scale,
                                const Eigen::Matrix3d& rotation,
                                const Eigen::Vector3d& translation = Eigen::Vector3d::Zero()) {
  TriangleMesh out = m;
  for (Eigen::Index i = 0; i < m.V.rows(); ++i)
    out.V.row(i) = (scale * (rotation * m.V.row(i).transpose()) + translation).transpose();
  return out;
}

inline TriangleMesh translated(const TriangleMesh& m, const Eigen::Vector3d& offset) {
  return transformed(m, 1.0, Eigen::Matrix3d::Identity(), offset);
}

/// Same surface with every face's orientation reversed (normals pointing inward).
inline TriangleMesh flipped(const TriangleMesh& m) {
  TriangleMesh out = m;
  out.F.col(1).swap(out.F.col(2));
  return out;
}

/// Icosahedron with every triangle split `subdivisions` times into four, projected onto the
/// sphere of `radius` about the origin: 10 * 4^s + 2 nearly uniform vertices.
inline TriangleMesh icosphere(double radius, int subdivisions) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> vertices = {
      {-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
      {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<int, 3>> faces = {
      {0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
      {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (auto& v : vertices) v.normalize();
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> midpoint_of_edge;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = midpoint_of_edge.find(key);
      if (it != midpoint_of_edge.end()) return it->second;
      vertices.push_back((vertices[a] + vertices[b]).normalized());
      const int index = static_cast<int>(vertices.size()) - 1;
      midpoint_of_edge.emplace(key, index);
      return index;
    };
    std::vector<std::array<int, 3>> finer;
    finer.reserve(4 * faces.size());
    for (const auto& f : faces) {
      const int ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]), ca = midpoint(f[2], f[0]);
      finer.push_back({f[0], ab, ca});
      finer.push_back({f[1], bc, ab});
      finer.push_back({f[2], ca, bc});
      finer.push_back({ab, bc, ca});
    }
    faces.swap(finer);
  }
  detail::MeshBuilder builder;
  for (const auto& v : vertices) builder.add_vertex(radius * v);
  for (const auto& f : faces) builder.add_triangle(f[0], f[1], f[2]);
  return builder.build();
}

/// Latitude-longitude sphere about the origin: `segments` vertices around each of
/// `rings` - 1 parallels, plus one vertex at each pole (z = +-radius).
inline TriangleMesh uv_sphere(double radius, int segments, int rings) {
  if (segments < 3 || rings < 2) throw std::invalid_argument("uv_sphere: segments >= 3, rings >= 2");
  detail::MeshBuilder builder;
  const int north = builder.add_vertex({0, 0, radius});
  std::vector<std::vector<int>> parallel(rings - 1);
  for (int i = 1; i < rings; ++i) {
    const double theta = detail::kPi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2.0 * detail::kPi * j / segments;
      parallel[i - 1].push_back(builder.add_vertex(
          radius * Eigen::Vector3d(std::sin(theta) * std::cos(phi),
                                   std::sin(theta) * std::sin(phi), std::cos(theta))));
    }
  }
  const int south = builder.add_vertex({0, 0, -radius});
  for (int j = 0; j < segments; ++j) {
    const int next = (j + 1) % segments;
    builder.add_triangle(north, parallel.front()[j], parallel.front()[next]);
    for (int i = 0; i + 1 < rings - 1; ++i)
      builder.add_quad(parallel[i][j], parallel[i + 1][j], parallel[i + 1][next],
                       parallel[i][next]);
    builder.add_triangle(parallel.back()[j], south, parallel.back()[next]);
  }
  return builder.build();
}

/// Cylinder about the z axis from z = -height/2 to +height/2: `segments` vertices around,
/// `rings` rows of quads along the axis. `capped` closes both ends with discs made of
/// `cap_rings` concentric rings (1 = a triangle fan); otherwise it is an open tube with two
/// boundary loops.
inline TriangleMesh cylinder(double radius, double height, int segments, int rings, bool capped,
                             int cap_rings = 1) {
  if (segments < 3 || rings < 1 || cap_rings < 1)
    throw std::invalid_argument("cylinder: segments >= 3, rings >= 1, cap_rings >= 1");
  detail::MeshBuilder builder;
  auto add_loop = [&](double r, double z) {
    std::vector<int> loop;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2.0 * detail::kPi * j / segments;
      loop.push_back(builder.add_vertex({r * std::cos(phi), r * std::sin(phi), z}));
    }
    return loop;
  };
  std::vector<std::vector<int>> row;
  for (int k = 0; k <= rings; ++k) row.push_back(add_loop(radius, -0.5 * height + height * k / rings));
  for (int k = 0; k < rings; ++k)
    for (int j = 0; j < segments; ++j) {
      const int next = (j + 1) % segments;
      builder.add_quad(row[k][j], row[k][next], row[k + 1][next], row[k + 1][j]);
    }
  if (capped) {
    // Each cap: loops shrinking towards a centre vertex; `outward_up` says whether the cap's
    // outward normal is +z (top) or -z (bottom), which decides the winding.
    auto add_cap = [&](const std::vector<int>& rim, double z, bool outward_up) {
      std::vector<int> outer = rim;
      for (int c = cap_rings - 1; c >= 1; --c) {
        const std::vector<int> inner = add_loop(radius * c / cap_rings, z);
        for (int j = 0; j < segments; ++j) {
          const int next = (j + 1) % segments;
          if (outward_up)
            builder.add_quad(outer[j], outer[next], inner[next], inner[j]);
          else
            builder.add_quad(outer[j], inner[j], inner[next], outer[next]);
        }
        outer = inner;
      }
      const int centre = builder.add_vertex({0, 0, z});
      for (int j = 0; j < segments; ++j) {
        const int next = (j + 1) % segments;
        if (outward_up)
          builder.add_triangle(centre, outer[j], outer[next]);
        else
          builder.add_triangle(centre, outer[next], outer[j]);
      }
    };
    add_cap(row.back(), 0.5 * height, true);
    add_cap(row.front(), -0.5 * height, false);
  }
  return builder.build();
}

/// Torus about the z axis: tube of radius `minor_radius` around the circle of radius
/// `major_radius` in the xy plane; `major_segments` vertices around z, `minor_segments` around
/// the tube. Principal curvatures: 1/r around the tube and cos(v)/(R + r cos(v)) along it, so
/// the Gaussian curvature is positive on the outer half (cos v > 0) and negative on the inner.
inline TriangleMesh torus(double major_radius, double minor_radius, int major_segments,
                          int minor_segments) {
  if (major_segments < 3 || minor_segments < 3)
    throw std::invalid_argument("torus: at least 3 segments each way");
  detail::MeshBuilder builder;
  auto index = [&](int i, int j) {
    return (i % major_segments) * minor_segments + (j % minor_segments);
  };
  for (int i = 0; i < major_segments; ++i) {
    const double u = 2.0 * detail::kPi * i / major_segments;
    for (int j = 0; j < minor_segments; ++j) {
      const double v = 2.0 * detail::kPi * j / minor_segments;
      const double ring = major_radius + minor_radius * std::cos(v);
      builder.add_vertex({ring * std::cos(u), ring * std::sin(u), minor_radius * std::sin(v)});
    }
  }
  // (d/du x d/dv) is the outward normal, so (u, v) increasing is counter-clockwise.
  for (int i = 0; i < major_segments; ++i)
    for (int j = 0; j < minor_segments; ++j)
      builder.add_quad(index(i, j), index(i + 1, j), index(i + 1, j + 1), index(i, j + 1));
  return builder.build();
}

/// The boundary of a union of grid cells: `occupied(i, j, k)` for 0 <= i < nx, 0 <= j < ny,
/// 0 <= k < nz says whether cell (i, j, k) is solid; cells have size `cell_size` and their
/// minimum corner at cell_size * (i, j, k). Every cell face is split into `subdivisions` by
/// `subdivisions` quads, so edges and faces of the solid have interior vertices.
/// The cells must not touch only along an edge or at a corner (that would be non-manifold).
inline TriangleMesh cell_solid(int nx, int ny, int nz,
                               const std::function<bool(int, int, int)>& occupied,
                               const Eigen::Vector3d& cell_size, int subdivisions) {
  if (subdivisions < 1) throw std::invalid_argument("cell_solid: subdivisions >= 1");
  const int n = subdivisions;
  auto solid = [&](int i, int j, int k) {
    return i >= 0 && j >= 0 && k >= 0 && i < nx && j < ny && k < nz && occupied(i, j, k);
  };
  detail::MeshBuilder builder;
  std::map<std::array<int, 3>, int> vertex_at;  // fine lattice point -> vertex (welding)
  auto lattice_vertex = [&](const std::array<int, 3>& p) {
    const auto it = vertex_at.find(p);
    if (it != vertex_at.end()) return it->second;
    const int v = builder.add_vertex({cell_size.x() * p[0] / n, cell_size.y() * p[1] / n,
                                      cell_size.z() * p[2] / n});
    vertex_at.emplace(p, v);
    return v;
  };
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        if (!solid(i, j, k)) continue;
        const std::array<int, 3> cell = {i, j, k};
        for (int axis = 0; axis < 3; ++axis)
          for (int side = 0; side < 2; ++side) {
            std::array<int, 3> neighbour = cell;
            neighbour[axis] += side == 0 ? -1 : 1;
            if (solid(neighbour[0], neighbour[1], neighbour[2])) continue;
            // Face spanned by axes b, c with e_b x e_c = +e_axis.
            const int b = (axis + 1) % 3, c = (axis + 2) % 3;
            for (int s = 0; s < n; ++s)
              for (int t = 0; t < n; ++t) {
                auto corner = [&](int ds, int dt) {
                  std::array<int, 3> p;
                  p[axis] = (cell[axis] + side) * n;
                  p[b] = cell[b] * n + s + ds;
                  p[c] = cell[c] * n + t + dt;
                  return lattice_vertex(p);
                };
                const int p00 = corner(0, 0), p10 = corner(1, 0), p11 = corner(1, 1),
                          p01 = corner(0, 1);
                if (side == 1)
                  builder.add_quad(p00, p10, p11, p01);
                else
                  builder.add_quad(p00, p01, p11, p10);
              }
          }
      }
  return builder.build();
}

/// Axis-aligned box of size sx by sy by sz centred at the origin; every face is a grid of
/// `subdivisions` by `subdivisions` quads.
inline TriangleMesh box(double sx, double sy, double sz, int subdivisions) {
  const TriangleMesh m = cell_solid(
      1, 1, 1, [](int, int, int) { return true; }, {sx, sy, sz}, subdivisions);
  return translated(m, {-0.5 * sx, -0.5 * sy, -0.5 * sz});
}

/// L-shaped prism: three cubes of side `cell` in the xz plane, (0,0), (1,0) and (0,1), extruded
/// over `depth_cells` cubes along y. Its one concave (reflex) edge runs along y at
/// x = z = cell; the rest of its edges are convex. Faces carry `subdivisions` quads per cell side.
inline TriangleMesh l_shape(double cell, int subdivisions, int depth_cells = 1) {
  return cell_solid(
      2, depth_cells, 2, [](int i, int, int k) { return !(i == 1 && k == 1); },
      {cell, cell, cell}, subdivisions);
}

/// A 3 by 3 by 1 slab of cubes of side `cell` with one cube on top of its centre: the four
/// edges where the top cube meets the slab are concave, all others convex.
inline TriangleMesh two_boxes_joined(double cell, int subdivisions) {
  return cell_solid(
      3, 3, 2, [](int i, int j, int k) { return k == 0 || (i == 1 && j == 1); },
      {cell, cell, cell}, subdivisions);
}

/// Icosphere with radial bumps: radius * (1 + amplitude * sin(lobes x) sin(lobes y)
/// sin(lobes z)) for unit direction (x, y, z); smooth, closed, with mean curvature of both
/// signs when amplitude * lobes^2 is large enough.
inline TriangleMesh bumpy_sphere(double radius, int subdivisions, double amplitude, double lobes) {
  TriangleMesh m = icosphere(1.0, subdivisions);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
    const Eigen::Vector3d d = m.V.row(i).normalized();
    const double r = radius * (1.0 + amplitude * std::sin(lobes * d.x()) *
                                         std::sin(lobes * d.y()) * std::sin(lobes * d.z()));
    m.V.row(i) = r * d.transpose();
  }
  return m;
}

}  // namespace test
}  // namespace meshseg
