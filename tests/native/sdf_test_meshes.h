#pragma once
/// \file sdf_test_meshes.h
/// \brief Small procedural meshes for the shape-diameter tests: an icosphere, a subdivided box,
/// a flat square. The closed ones are outward-oriented (counter-clockwise seen from outside).

#include "meshseg/mesh.h"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <tuple>
#include <utility>
#include <vector>

namespace meshseg::sdf_test {

struct TriangleArrays {
  MatrixX3d V;
  MatrixX3i F;
};

inline TriangleArrays to_arrays(const std::vector<Eigen::Vector3d>& vertices,
                                const std::vector<std::array<int, 3>>& faces) {
  TriangleArrays out;
  out.V.resize(static_cast<Eigen::Index>(vertices.size()), 3);
  out.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t i = 0; i < vertices.size(); ++i)
    out.V.row(static_cast<Eigen::Index>(i)) = vertices[i].transpose();
  for (std::size_t i = 0; i < faces.size(); ++i)
    for (int k = 0; k < 3; ++k) out.F(static_cast<Eigen::Index>(i), k) = faces[i][k];
  return out;
}

/// Icosahedron subdivided `levels` times, vertices projected onto the sphere (20 * 4^levels
/// faces).
inline TriangleArrays icosphere(double radius, int levels,
                                const Eigen::Vector3d& centre = Eigen::Vector3d::Zero()) {
  const double t = 0.5 * (1.0 + std::sqrt(5.0));
  std::vector<Eigen::Vector3d> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p.normalize();
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<int, int>, int> midpoint;
    auto middle = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      const int id = static_cast<int>(v.size()) - 1;
      midpoint.emplace(key, id);
      return id;
    };
    std::vector<std::array<int, 3>> finer;
    finer.reserve(4 * f.size());
    for (const auto& tri : f) {
      const int ab = middle(tri[0], tri[1]), bc = middle(tri[1], tri[2]),
                ca = middle(tri[2], tri[0]);
      finer.push_back({tri[0], ab, ca});
      finer.push_back({tri[1], bc, ab});
      finer.push_back({tri[2], ca, bc});
      finer.push_back({ab, bc, ca});
    }
    f.swap(finer);
  }
  for (auto& p : v) p = centre + radius * p;
  return to_arrays(v, f);
}

/// Axis-aligned box [0, size.x] x [0, size.y] x [0, size.z], each side cut into a grid of
/// roughly square cells of side `cell` (at least one cell per side), two triangles per cell.
inline TriangleArrays box(const Eigen::Vector3d& size, double cell) {
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<int, 3>> f;
  std::array<int, 3> cells{};
  for (int k = 0; k < 3; ++k) cells[k] = std::max(1, static_cast<int>(std::lround(size(k) / cell)));
  // Vertices on the box's edges are shared by two sides: weld them by integer grid position.
  std::map<std::tuple<int, int, int>, int> index;
  auto vertex = [&](const std::array<int, 3>& g) {
    const auto key = std::make_tuple(g[0], g[1], g[2]);
    const auto it = index.find(key);
    if (it != index.end()) return it->second;
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) p(k) = size(k) * g[k] / cells[k];
    v.push_back(p);
    const int id = static_cast<int>(v.size()) - 1;
    index.emplace(key, id);
    return id;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;  // u x w = +axis
      for (int i = 0; i < cells[u]; ++i)
        for (int j = 0; j < cells[w]; ++j) {
          auto corner = [&](int di, int dj) {
            std::array<int, 3> g{};
            g[axis] = side * cells[axis];
            g[u] = i + di;
            g[w] = j + dj;
            return vertex(g);
          };
          const int a = corner(0, 0), b = corner(1, 0), c = corner(1, 1), d = corner(0, 1);
          // Counter-clockwise in (u, w) faces +axis: keep it on the high side, flip on the low.
          if (side == 1) {
            f.push_back({a, b, c});
            f.push_back({a, c, d});
          } else {
            f.push_back({a, c, b});
            f.push_back({a, d, c});
          }
        }
    }
  return to_arrays(v, f);
}

/// Unit square in the z = 0 plane, n x n cells: an open sheet with no inside.
inline TriangleArrays open_square(int n) {
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<int, 3>> f;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) v.emplace_back(double(i) / n, double(j) / n, 0.0);
  auto id = [&](int i, int j) { return i * (n + 1) + j; };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      f.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      f.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return to_arrays(v, f);
}

/// `mesh` without the faces whose centroid satisfies `drop`. Vertices are kept, so some may end
/// up in no face (which the mesh type allows).
template <typename Predicate>
TriangleArrays without_faces(const TriangleArrays& mesh, Predicate drop) {
  TriangleArrays out;
  out.V = mesh.V;
  std::vector<int> kept;
  for (int f = 0; f < static_cast<int>(mesh.F.rows()); ++f) {
    const Eigen::Vector3d c =
        (mesh.V.row(mesh.F(f, 0)) + mesh.V.row(mesh.F(f, 1)) + mesh.V.row(mesh.F(f, 2)))
            .transpose() /
        3.0;
    if (!drop(c)) kept.push_back(f);
  }
  out.F.resize(static_cast<Eigen::Index>(kept.size()), 3);
  for (std::size_t i = 0; i < kept.size(); ++i)
    out.F.row(static_cast<Eigen::Index>(i)) = mesh.F.row(kept[i]);
  return out;
}

/// Both meshes in one pair of arrays (two connected components).
inline TriangleArrays concatenate(const TriangleArrays& a, const TriangleArrays& b) {
  TriangleArrays out;
  out.V.resize(a.V.rows() + b.V.rows(), 3);
  out.V << a.V, b.V;
  out.F.resize(a.F.rows() + b.F.rows(), 3);
  out.F << a.F, (b.F.array() + static_cast<std::int32_t>(a.V.rows())).matrix();
  return out;
}

}  // namespace meshseg::sdf_test
