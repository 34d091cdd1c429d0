#pragma once
/// \file ldlt3.h
/// \brief Eigen::LDLT<Eigen::Matrix3d> (Eigen 3.4's unblocked lower LDLT with diagonal pivoting,
/// and its solve) written out for one 3 by 3 matrix: the same operations in the same order, so
/// the factors, info() and solve() are the same bit for bit (tests/native/test_curvature.cpp
/// compares them), without Eigen's dynamic-size blocks (a quarter of Rusinkiewicz's face fit).

#include <Eigen/Core>

#include <cmath>
#include <limits>
#include <utility>

namespace meshseg::detail {

class Ldlt3 {
 public:
  /// Factors the symmetric `a` (its lower triangle is read), as LDLT::compute().
  explicit Ldlt3(const Eigen::Matrix3d& a) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j <= i; ++j) m_[i][j] = a(i, j);
    bool found_zero_pivot = false;
    for (int k = 0; k < 3; ++k) {
      // The largest |diagonal| from k on, the first of equal ones (Eigen's maxCoeff visitor).
      int p = k;
      double biggest = std::abs(m_[k][k]);
      for (int i = k + 1; i < 3; ++i)
        if (std::abs(m_[i][i]) > biggest) {
          biggest = std::abs(m_[i][i]);
          p = i;
        }
      transposition_[k] = p;
      if (p != k) {  // the symmetric swap of k and p on the lower triangle
        for (int j = 0; j < k; ++j) std::swap(m_[k][j], m_[p][j]);
        for (int i = p + 1; i < 3; ++i) std::swap(m_[i][k], m_[i][p]);
        std::swap(m_[k][k], m_[p][p]);
        for (int i = k + 1; i < p; ++i) std::swap(m_[i][k], m_[p][i]);
      }
      if (k > 0) {
        double temp[2];
        for (int j = 0; j < k; ++j) temp[j] = m_[j][j] * m_[k][j];
        double dot = m_[k][0] * temp[0];
        if (k == 2) dot = dot + m_[k][1] * temp[1];
        m_[k][k] -= dot;
        if (k == 1) m_[2][1] -= m_[2][0] * temp[0];
      }
      const double pivot = m_[k][k];
      const bool pivot_is_valid = std::abs(pivot) > 0.0;
      if (k == 0 && !pivot_is_valid) {  // a zero diagonal: done, ok if the matrix is zero
        for (int j = 0; j < 3; ++j) transposition_[j] = j;
        ok_ = m_[1][0] == 0.0 && m_[2][0] == 0.0 && m_[2][1] == 0.0;
        return;
      }
      if (k < 2) {
        if (pivot_is_valid) {
          for (int i = k + 1; i < 3; ++i) m_[i][k] /= pivot;
        } else {
          for (int i = k + 1; i < 3; ++i) ok_ = ok_ && m_[i][k] == 0.0;
        }
      }
      if (found_zero_pivot && pivot_is_valid)
        ok_ = false;
      else if (!pivot_is_valid)
        found_zero_pivot = true;
    }
  }

  /// LDLT::info() == Eigen::Success.
  bool ok() const { return ok_; }
  /// D of the pivoted factorisation (LDLT::vectorD()).
  double d(int i) const { return m_[i][i]; }
  /// LDLT::matrixLDLT()(i, j) for i >= j.
  double factor(int i, int j) const { return m_[i][j]; }

  /// LDLT::solve(b): P, L, D (its pseudo-inverse), L^T, P^T.
  Eigen::Vector3d solve(const Eigen::Vector3d& b) const {
    double x[3] = {b(0), b(1), b(2)};
    for (int k = 0; k < 3; ++k) std::swap(x[k], x[transposition_[k]]);
    x[1] -= m_[1][0] * x[0];
    x[2] -= m_[2][0] * x[0] + m_[2][1] * x[1];
    for (int i = 0; i < 3; ++i) {
      if (std::abs(m_[i][i]) > std::numeric_limits<double>::min())
        x[i] /= m_[i][i];
      else
        x[i] = 0.0;
    }
    x[1] -= m_[2][1] * x[2];
    x[0] -= m_[1][0] * x[1] + m_[2][0] * x[2];
    for (int k = 2; k >= 0; --k) std::swap(x[k], x[transposition_[k]]);
    return {x[0], x[1], x[2]};
  }

 private:
  double m_[3][3] = {};
  int transposition_[3] = {0, 1, 2};
  bool ok_ = true;
};

}  // namespace meshseg::detail
