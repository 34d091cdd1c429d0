// Generalised winding number (winding_number.h): the solid angle of each triangle by Van
// Oosterom and Strackee's formula (1983), summed over the faces.
#include "meshseg/winding_number.h"

#include <tbb/parallel_for.h>

#include <cmath>

namespace meshseg {
namespace {

double winding_number_at(const Mesh& mesh, const Eigen::Vector3d& p) {
  const MatrixX3d& V = mesh.positions();
  const MatrixX3i& F = mesh.faces();
  double sum = 0.0;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d a = V.row(F(f, 0)).transpose() - p;
    const Eigen::Vector3d b = V.row(F(f, 1)).transpose() - p;
    const Eigen::Vector3d c = V.row(F(f, 2)).transpose() - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double det = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    sum += 2.0 * std::atan2(det, den);
  }
  return sum / (4.0 * 3.14159265358979323846);
}

}  // namespace

VectorXd winding_numbers(const Mesh& mesh, const MatrixX3d& points) {
  VectorXd w(points.rows());
  tbb::parallel_for(Eigen::Index{0}, points.rows(), [&](Eigen::Index i) {
    w(i) = winding_number_at(mesh, points.row(i).transpose());
  });
  return w;
}

bool inside_mesh(const Mesh& mesh, const Eigen::Vector3d& point) {
  return std::abs(winding_number_at(mesh, point)) >= 0.5;
}

}  // namespace meshseg
