// Tests of the shape diameter function (Shapira, Shamir, Cohen-Or 2008; SPEC 2) on shapes whose
// SDF is known in closed form: a sphere (chord 2 r cos(theta) at angle theta to the inward
// normal), a thin slab (thickness / cos(theta)), plus invariance, open meshes and bad options.

#include "meshseg/errors.h"
#include "meshseg/mesh.h"
#include "meshseg/mesh_io.h"
#include "meshseg/shape_diameter.h"
#include "sdf_test_meshes.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

namespace meshseg {
namespace {

using sdf_test::TriangleArrays;

Mesh make_mesh(const TriangleArrays& m) { return Mesh::from_arrays(m.V, m.F); }

/// The SDF the ray set predicts for a face whose ray at angle theta to the axis has length
/// `length_at(cos theta)`: the same median / standard-deviation filter and 1/angle weights as
/// the implementation, computed independently here from the published ray set.
template <typename LengthOfCosine>
double predicted_sdf(const ShapeDiameterOptions& options, LengthOfCosine length_at) {
  const MatrixX3d dirs = shape_diameter_ray_directions(options);
  const VectorXd weights = shape_diameter_ray_weights(options);
  std::vector<double> lengths;
  for (Eigen::Index r = 0; r < dirs.rows(); ++r) lengths.push_back(length_at(dirs(r, 2)));
  std::vector<double> sorted = lengths;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t n = sorted.size();
  const double median = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  double mean = 0.0, variance = 0.0;
  for (double l : lengths) mean += l / n;
  for (double l : lengths) variance += (l - mean) * (l - mean) / n;
  const double band = options.outlier_deviations * std::sqrt(variance);
  double sum = 0.0, weight = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    if (std::abs(lengths[i] - median) <= band) {
      sum += weights(static_cast<Eigen::Index>(i)) * lengths[i];
      weight += weights(static_cast<Eigen::Index>(i));
    }
  return weight > 0.0 ? sum / weight : median;
}

double predicted_sphere_sdf(double radius, const ShapeDiameterOptions& options = {}) {
  return predicted_sdf(options, [&](double c) { return 2.0 * radius * c; });
}

Eigen::Vector3d face_centroid(const TriangleArrays& m, int f) {
  return (m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)) + m.V.row(m.F(f, 2))).transpose() / 3.0;
}

void expect_all_finite(const ShapeDiameter& s) {
  for (Eigen::Index i = 0; i < s.face_raw.size(); ++i) ASSERT_TRUE(std::isfinite(s.face_raw(i)));
  for (Eigen::Index i = 0; i < s.vertex_raw.size(); ++i) {
    ASSERT_TRUE(std::isfinite(s.vertex_raw(i)));
    ASSERT_TRUE(std::isfinite(s.vertex_normalized(i)));
    ASSERT_GE(s.vertex_normalized(i), 0.0);
    ASSERT_LE(s.vertex_normalized(i), 1.0);
  }
}

TEST(ShapeDiameterRays, PatternIsInsideTheConeWithBoundedAxisWeight) {
  for (int num_rays : {1, 2, 7, 25, 30, 64}) {
    for (double cone : {30.0, 120.0, 170.0}) {
      ShapeDiameterOptions o;
      o.num_rays = num_rays;
      o.cone_angle_degrees = cone;
      const MatrixX3d d = shape_diameter_ray_directions(o);
      const VectorXd w = shape_diameter_ray_weights(o);
      ASSERT_EQ(d.rows(), num_rays);
      ASSERT_EQ(w.size(), num_rays);
      const double half = 0.5 * cone * M_PI / 180.0;
      EXPECT_NEAR(d(0, 2), 1.0, 1e-15) << "the first ray is the cone axis";
      double smallest_angle = std::numeric_limits<double>::infinity();
      for (int r = 0; r < num_rays; ++r) {
        EXPECT_NEAR(d.row(r).norm(), 1.0, 1e-12);
        const double angle = std::acos(std::clamp(d(r, 2), -1.0, 1.0));
        EXPECT_LE(angle, half + 1e-12);
        EXPECT_GT(w(r), 0.0);
        EXPECT_TRUE(std::isfinite(w(r)));
        if (angle > 1e-9) {
          EXPECT_NEAR(w(r), 1.0 / angle, 1e-9 / angle) << "weight is 1 / angle to the axis";
          smallest_angle = std::min(smallest_angle, angle);
        }
      }
      if (num_rays > 1) {
        EXPECT_NEAR(w(0), 1.0 / smallest_angle, 1e-9 / smallest_angle);
      }
    }
  }
  // Deterministic: the same pattern every call.
  EXPECT_EQ(shape_diameter_ray_directions(), shape_diameter_ray_directions());
}

TEST(ShapeDiameter, SphereMatchesTheRaySetPrediction) {
  const double radius = 2.5;
  const TriangleArrays sphere = sdf_test::icosphere(radius, 4, {1.0, -2.0, 0.5});
  const Mesh mesh = make_mesh(sphere);
  const ShapeDiameter s = shape_diameter(mesh);
  const double expected = predicted_sphere_sdf(radius);
  ASSERT_EQ(s.face_raw.size(), mesh.num_faces());
  ASSERT_EQ(s.vertex_raw.size(), mesh.num_vertices());
  double worst = 0.0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    EXPECT_EQ(s.face_has_hit(f), 1) << "face " << f;
    worst = std::max(worst, std::abs(s.face_raw(f) - expected) / expected);
  }
  EXPECT_LT(worst, 0.03) << "expected " << expected;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    EXPECT_NEAR(s.vertex_raw(v), expected, 0.03 * expected);
  expect_all_finite(s);
}

TEST(ShapeDiameter, SphereFollowsTheOptions) {
  const double radius = 1.0;
  const Mesh mesh = make_mesh(sdf_test::icosphere(radius, 4));
  ShapeDiameterOptions o;
  o.num_rays = 12;
  o.cone_angle_degrees = 60.0;
  o.outlier_deviations = std::numeric_limits<double>::infinity();  // filter off
  const ShapeDiameter s = shape_diameter(mesh, o);
  const double expected = predicted_sphere_sdf(radius, o);
  for (int f = 0; f < mesh.num_faces(); ++f)
    ASSERT_NEAR(s.face_raw(f), expected, 0.03 * expected) << "face " << f;
}

TEST(ShapeDiameter, ThinSlabGivesItsThickness) {
  const double thickness = 0.05;
  const TriangleArrays slab = sdf_test::box({1.0, 1.0, thickness}, 0.025);
  const Mesh mesh = make_mesh(slab);
  const ShapeDiameter s = shape_diameter(mesh);
  // Every ray from the middle of a big side crosses the slab: length thickness / cos(theta).
  const double expected = predicted_sdf({}, [&](double c) { return thickness / c; });
  int checked = 0;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3d c = face_centroid(slab, f);
    const bool big_side = std::abs(mesh.face_normals()(f, 2)) > 0.99;
    if (!big_side || std::abs(c.x() - 0.5) > 0.3 || std::abs(c.y() - 0.5) > 0.3) continue;
    ++checked;
    EXPECT_NEAR(s.face_raw(f), expected, 0.01 * expected) << "face " << f;
    EXPECT_GT(s.face_raw(f), thickness * (1.0 - 1e-6));
    EXPECT_LT(s.face_raw(f), thickness * 1.5);
  }
  EXPECT_GT(checked, 1000);
  expect_all_finite(s);
}

TEST(ShapeDiameter, InvariantUnderScaleAndRotation) {
  // A box with two spheres: thick and thin parts, so the normalised field is not trivial.
  TriangleArrays shape =
      sdf_test::concatenate(sdf_test::box({1.0, 0.6, 0.2}, 0.05),
                            sdf_test::concatenate(sdf_test::icosphere(0.3, 3, {2.0, 0.3, 0.1}),
                                                  sdf_test::icosphere(0.1, 3, {-0.5, 0.3, 0.1})));
  const ShapeDiameter reference = shape_diameter(make_mesh(shape));

  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, -0.5).normalized()).toRotationMatrix();
  TriangleArrays moved = shape;
  for (Eigen::Index i = 0; i < moved.V.rows(); ++i)
    moved.V.row(i) =
        (10.0 * rotation * shape.V.row(i).transpose() + Eigen::Vector3d(3.0, -7.0, 11.0))
            .transpose();
  const ShapeDiameter s = shape_diameter(make_mesh(moved));

  // Embree intersects in single precision: a few 1e-7 of relative round-off per ray, so the
  // stated tolerance is 1e-5 (measured: about 2e-6).
  constexpr double kRelative = 1e-5;
  double worst_normalized = 0.0, worst_raw = 0.0;
  for (Eigen::Index v = 0; v < s.vertex_raw.size(); ++v) {
    worst_normalized = std::max(worst_normalized,
                                std::abs(s.vertex_normalized(v) - reference.vertex_normalized(v)));
    worst_raw = std::max(worst_raw, std::abs(s.vertex_raw(v) - 10.0 * reference.vertex_raw(v)) /
                                        (10.0 * reference.vertex_raw(v)));
  }
  std::cout << "[ scale+rotation ] max |d normalized| " << worst_normalized
            << ", max relative d raw " << worst_raw << "\n";
  EXPECT_LT(worst_normalized, kRelative);
  EXPECT_LT(worst_raw, kRelative);
}

TEST(ShapeDiameter, NormalizationIsTheAlphaLogCurve) {
  const TriangleArrays shape =
      sdf_test::concatenate(sdf_test::icosphere(1.0, 2), sdf_test::box({0.3, 0.3, 2.0}, 0.1));
  ShapeDiameterOptions o;
  o.normalization_alpha = 4.0;
  const ShapeDiameter s = shape_diameter(make_mesh(shape), o);
  const double lo = s.vertex_raw.minCoeff(), hi = s.vertex_raw.maxCoeff();
  ASSERT_GT(hi - lo, 0.1 * hi);
  for (Eigen::Index v = 0; v < s.vertex_raw.size(); ++v) {
    const double expected =
        std::log(4.0 * (s.vertex_raw(v) - lo) / (hi - lo) + 1.0) / std::log(5.0);
    ASSERT_NEAR(s.vertex_normalized(v), expected, 1e-12);
  }
  EXPECT_DOUBLE_EQ(s.vertex_normalized.minCoeff(), 0.0);
  EXPECT_DOUBLE_EQ(s.vertex_normalized.maxCoeff(), 1.0);
}

TEST(ShapeDiameter, SphereWithHoleUsesTheFallbackWhereRaysEscape) {
  const double radius = 1.0;
  // Keep the cap below z = -0.5 r: from its bottom, every ray within 60 degrees of the inward
  // normal leaves through the opening.
  const TriangleArrays cap =
      sdf_test::without_faces(sdf_test::icosphere(radius, 4),
                              [&](const Eigen::Vector3d& c) { return c.z() > -0.5 * radius; });
  const Mesh mesh = make_mesh(cap);
  const ShapeDiameter s = shape_diameter(mesh);
  expect_all_finite(s);
  double hit_area = 0.0, hit_sum = 0.0;
  int with_hit = 0, without_hit = 0;
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (s.face_has_hit(f)) {
      ++with_hit;
      hit_area += mesh.face_areas()(f);
      hit_sum += mesh.face_areas()(f) * s.face_raw(f);
    } else {
      ++without_hit;
    }
  ASSERT_GT(with_hit, 0);
  ASSERT_GT(without_hit, 0);
  const double fallback = hit_sum / hit_area;
  for (int f = 0; f < mesh.num_faces(); ++f)
    if (!s.face_has_hit(f)) {
      EXPECT_NEAR(s.face_raw(f), fallback, 1e-12 * fallback);
    }
  // Unused vertices (of the removed faces) get a finite value too.
  EXPECT_EQ(s.vertex_raw.size(), cap.V.rows());
}

TEST(ShapeDiameter, OpenSquareHasNoHitsAndFiniteValues) {
  const Mesh mesh = make_mesh(sdf_test::open_square(8));
  const ShapeDiameter s = shape_diameter(mesh);
  expect_all_finite(s);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    EXPECT_EQ(s.face_has_hit(f), 0);
    EXPECT_EQ(s.face_raw(f), 0.0) << "no face has a hit: the fallback is 0";
  }
  for (Eigen::Index v = 0; v < s.vertex_normalized.size(); ++v)
    EXPECT_EQ(s.vertex_normalized(v), 0.5) << "a constant field normalises to 0.5";
}

TEST(ShapeDiameter, TwoComponentsGetTheirOwnDiameters) {
  const double big = 1.0, small = 0.25;
  const TriangleArrays a = sdf_test::icosphere(big, 4, {0.0, 0.0, 0.0});
  const TriangleArrays b = sdf_test::icosphere(small, 4, {1.6, 0.0, 0.0});
  const Mesh mesh = make_mesh(sdf_test::concatenate(a, b));
  const ShapeDiameter s = shape_diameter(mesh);
  const int split = static_cast<int>(a.F.rows());
  const double expected_big = predicted_sphere_sdf(big),
               expected_small = predicted_sphere_sdf(small);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const double expected = f < split ? expected_big : expected_small;
    ASSERT_NEAR(s.face_raw(f), expected, 0.03 * expected) << "face " << f;
  }
}

TEST(ShapeDiameter, IsDeterministic) {
  const Mesh mesh = make_mesh(
      sdf_test::concatenate(sdf_test::icosphere(1.0, 3), sdf_test::box({0.3, 0.3, 2.0}, 0.05)));
  const ShapeDiameter a = shape_diameter(mesh), b = shape_diameter(mesh);
  EXPECT_EQ(a.face_raw, b.face_raw);
  EXPECT_EQ(a.vertex_normalized, b.vertex_normalized);
}

TEST(ShapeDiameter, RejectsOptionsOutOfRange) {
  const Mesh mesh = make_mesh(sdf_test::icosphere(1.0, 1));
  auto with = [](auto change) {
    ShapeDiameterOptions o;
    change(o);
    return o;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<ShapeDiameterOptions> bad = {
      with([](auto& o) { o.num_rays = 0; }),
      with([](auto& o) { o.num_rays = -3; }),
      with([](auto& o) { o.cone_angle_degrees = 0.0; }),
      with([](auto& o) { o.cone_angle_degrees = -10.0; }),
      with([](auto& o) { o.cone_angle_degrees = 180.0; }),
      with([&](auto& o) { o.cone_angle_degrees = nan; }),
      with([](auto& o) { o.normalization_alpha = 0.0; }),
      with([](auto& o) { o.normalization_alpha = -1.0; }),
      with([&](auto& o) { o.normalization_alpha = nan; }),
      with([](auto& o) { o.outlier_deviations = -1.0; }),
      with([&](auto& o) { o.outlier_deviations = nan; }),
  };
  for (const ShapeDiameterOptions& o : bad) {
    EXPECT_THROW(shape_diameter(mesh, o), InvalidInput);
    EXPECT_THROW(shape_diameter_ray_directions(o), InvalidInput);
    EXPECT_THROW(shape_diameter_ray_weights(o), InvalidInput);
  }
}

TEST(ShapeDiameter, FiniteWithAHitOnAlmostEveryFaceOfPrincetonModel284) {
  const std::string path = std::string(MESHSEG_SHARED_DATA) + "/princeton-seg/off/284.off";
  if (!std::ifstream(path).good()) GTEST_SKIP() << path << " not found (shared data absent)";
  const LoadedMesh loaded = load_mesh_file(path);
  const Mesh mesh = Mesh::from_arrays(loaded.V, loaded.F);
  const ShapeDiameter s = shape_diameter(mesh);  // its time: bench/bench_features.cpp
  int with_hit = 0;
  for (Eigen::Index f = 0; f < s.face_has_hit.size(); ++f) with_hit += s.face_has_hit(f);
  expect_all_finite(s);
  EXPECT_GT(with_hit, 0.95 * mesh.num_faces());
}

}  // namespace
}  // namespace meshseg
