/// \file shape_diameter.cpp
/// \brief Shape diameter function (Shapira, Shamir, Cohen-Or, "Consistent mesh partitioning and
/// skeletonisation using the shape diameter function", The Visual Computer 2008), rays cast with
/// Embree 3.
///
/// Everything is computed on the normalised mesh (unit Mesh::scale()), so the ray
/// epsilon and the "constant field" tolerance do not depend on the input's scale; raw values are
/// multiplied by Mesh::scale() at the end to give them in the input's units.

#include "meshseg/shape_diameter.h"

#include "meshseg/errors.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

namespace meshseg {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// More rays than this per face is certainly a mistake (and would only cost memory and time).
constexpr int kMaxRays = 4096;
/// Ray tnear (normalised units, i.e. a fraction of Mesh::scale()): rays start at the
/// face centroid. The origin face is rejected in the filter anyway; tnear only keeps float
/// round-off at the origin from producing zero-length hits on the origin's neighbours.
constexpr float kRayNear = 1e-6f;
/// Vertex SDF ranges below this (normalised units) count as a constant field.
constexpr double kConstantFieldRange = 1e-12;
/// Normalised value of a constant field: no part is thicker than another, so every vertex gets
/// the middle of [0, 1] rather than either extreme.
constexpr double kConstantFieldNormalized = 0.5;

void validate(const ShapeDiameterOptions& o) {
  std::ostringstream s;
  if (o.num_rays < 1 || o.num_rays > kMaxRays)
    s << "shape_diameter: num_rays must be in [1, " << kMaxRays << "], got " << o.num_rays;
  else if (!(o.cone_angle_degrees > 0.0 && o.cone_angle_degrees < 180.0))
    s << "shape_diameter: cone_angle_degrees must be in (0, 180), got " << o.cone_angle_degrees;
  else if (!(o.normalization_alpha > 0.0) || !std::isfinite(o.normalization_alpha))
    s << "shape_diameter: normalization_alpha must be finite and > 0, got "
      << o.normalization_alpha;
  else if (!(o.outlier_deviations >= 0.0))  // +inf allowed: it switches the filter off
    s << "shape_diameter: outlier_deviations must be >= 0, got " << o.outlier_deviations;
  else
    return;
  throw InvalidInput(s.str());
}

/// One ray of the pattern: its angle to the cone axis and its azimuth around it.
struct PatternRay {
  double polar;
  double azimuth;
};

/// The fixed ray pattern (Shapira et al. 2008 cast "rays inside a cone"; the pattern itself is
/// ours). One ray along the axis, the others on K concentric rings. Ring k (1..K) sits in the
/// middle of the k-th of K equal polar bands of the cone, and the rays are shared among the
/// rings in proportion to sin(polar angle), i.e. to the solid angle of the band, so the pattern
/// samples the cone roughly uniformly. K = round(sqrt((n-1)/3)) keeps the spacing along a ring
/// close to the spacing between rings (n = 30: K = 3 rings at 10, 30, 50 degrees of a 120 degree
/// cone with 4, 10 and 15 rays). Each ring is turned by a golden-ratio fraction of its spacing so
/// the rings' rays do not line up radially. Identical for every face; the face frame rotates it.
std::vector<PatternRay> ray_pattern(const ShapeDiameterOptions& o) {
  const int n = o.num_rays;
  const double half_angle = 0.5 * o.cone_angle_degrees * kPi / 180.0;
  std::vector<PatternRay> rays;
  rays.reserve(n);
  rays.push_back({0.0, 0.0});
  if (n == 1) return rays;

  const int others = n - 1;
  const int rings = std::max(1, static_cast<int>(std::lround(std::sqrt(others / 3.0))));
  std::vector<double> polar(rings), share(rings);
  double share_sum = 0.0;
  for (int k = 0; k < rings; ++k) {
    polar[k] = half_angle * (k + 0.5) / rings;
    share[k] = std::sin(polar[k]);
    share_sum += share[k];
  }
  // Largest-remainder rounding so the counts add up to exactly n - 1 (ties: inner ring first).
  std::vector<int> count(rings);
  std::vector<double> remainder(rings);
  int assigned = 0;
  for (int k = 0; k < rings; ++k) {
    const double exact = others * share[k] / share_sum;
    count[k] = static_cast<int>(std::floor(exact));
    remainder[k] = exact - count[k];
    assigned += count[k];
  }
  std::vector<int> order(rings);
  for (int k = 0; k < rings; ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return remainder[a] > remainder[b]; });
  for (int i = 0; assigned < others; ++i, ++assigned) ++count[order[i % rings]];

  const double golden_fraction = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int k = 0; k < rings; ++k) {
    const double turn = std::fmod((k + 1) * golden_fraction, 1.0);
    for (int j = 0; j < count[k]; ++j)
      rays.push_back({polar[k], 2.0 * kPi * (j + turn) / count[k]});
  }
  return rays;
}

/// Shapira et al. 2008 weight rays by the inverse of their angle to the cone axis. The axis ray
/// (angle 0) would get an infinite weight; it gets the weight of the innermost ring instead, the
/// smallest angle the pattern resolves.
std::vector<double> pattern_weights(const std::vector<PatternRay>& rays,
                                    const ShapeDiameterOptions& o) {
  double smallest_polar = std::numeric_limits<double>::infinity();
  for (const PatternRay& r : rays)
    if (r.polar > 0.0) smallest_polar = std::min(smallest_polar, r.polar);
  if (!std::isfinite(smallest_polar))  // the axis ray alone
    smallest_polar = 0.5 * o.cone_angle_degrees * kPi / 180.0;
  std::vector<double> w(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i)
    w[i] = 1.0 / std::max(rays[i].polar, smallest_polar);
  return w;
}

// ---------------------------------------------------------------------------------------------
// Embree resources. One device and one scene per call, released on every path out.

/// The first error Embree reports through its callback, kept for the exception message.
struct EmbreeErrorLog {
  std::mutex mutex;
  std::string message;
};

void record_embree_error(void* user, RTCError code, const char* text) {
  auto* log = static_cast<EmbreeErrorLog*>(user);
  std::lock_guard<std::mutex> lock(log->mutex);
  if (log->message.empty())
    log->message = "Embree error " + std::to_string(static_cast<int>(code)) + ": " +
                   (text != nullptr ? text : "(no message)");
}

class EmbreeDevice {
 public:
  EmbreeDevice() {
    device_ = rtcNewDevice(nullptr);
    if (device_ == nullptr)
      throw ComputationError("shape_diameter: rtcNewDevice failed (Embree error " +
                             std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
    rtcSetDeviceErrorFunction(device_, record_embree_error, &log_);
  }
  ~EmbreeDevice() { rtcReleaseDevice(device_); }
  EmbreeDevice(const EmbreeDevice&) = delete;
  EmbreeDevice& operator=(const EmbreeDevice&) = delete;

  RTCDevice get() const { return device_; }

  /// Throws ComputationError if Embree reported an error since the last check.
  void check(const char* step) {
    const RTCError code = rtcGetDeviceError(device_);
    std::string message;
    {
      std::lock_guard<std::mutex> lock(log_.mutex);
      message.swap(log_.message);
    }
    if (code == RTC_ERROR_NONE && message.empty()) return;
    if (message.empty()) message = "Embree error " + std::to_string(static_cast<int>(code));
    throw ComputationError(std::string("shape_diameter: ") + step + " failed: " + message);
  }

 private:
  RTCDevice device_ = nullptr;
  EmbreeErrorLog log_;
};

/// Owns one reference to an Embree object (scene or geometry).
template <typename Handle, void (*Release)(Handle)>
class EmbreeHandle {
 public:
  explicit EmbreeHandle(Handle h) : handle_(h) {}
  ~EmbreeHandle() {
    if (handle_ != nullptr) Release(handle_);
  }
  EmbreeHandle(const EmbreeHandle&) = delete;
  EmbreeHandle& operator=(const EmbreeHandle&) = delete;
  Handle get() const { return handle_; }

 private:
  Handle handle_;
};
using EmbreeScene = EmbreeHandle<RTCScene, rtcReleaseScene>;
using EmbreeGeometry = EmbreeHandle<RTCGeometry, rtcReleaseGeometry>;

/// The intersect context handed to the filter. Embree passes our RTCIntersectContext pointer
/// back to the filter, so the extra field rides along behind it (the pattern of Embree's own
/// tutorials).
struct SdfIntersectContext {
  RTCIntersectContext embree;  // must stay first
  unsigned origin_face;
};

/// Shapira et al. 2008 ignore intersections "with normals pointing in the same direction as the
/// ray": only the inner side of the opposite wall counts. Our normals point outward, so here
/// that reads the other way round: a hit counts when the hit face's outward normal has a
/// positive dot product with the ray (the ray leaves the volume through it). Embree's geometry
/// normal Ng points to the side from which the triangle is counter-clockwise, i.e. along our
/// outward normal (the sphere tests fail otherwise). Using it instead of a normal array of our
/// own saves a random memory access per hit (a few percent on 284.off). Rejected hits make
/// Embree continue the traversal, so the ray goes on to the next candidate.
void keep_inner_side_hits(const RTCFilterFunctionNArguments* args) {
  const auto* context = reinterpret_cast<const SdfIntersectContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    const float facing =
        RTCHitN_Ng_x(args->hit, args->N, i) * RTCRayN_dir_x(args->ray, args->N, i) +
        RTCHitN_Ng_y(args->hit, args->N, i) * RTCRayN_dir_y(args->ray, args->N, i) +
        RTCHitN_Ng_z(args->hit, args->N, i) * RTCRayN_dir_z(args->ray, args->N, i);
    if (!(facing > 0.0f) || RTCHitN_primID(args->hit, args->N, i) == context->origin_face)
      args->valid[i] = 0;
  }
}

/// Casts the rays of one face and appends the length and weight of every ray with a valid hit.
/// One rtcIntersect1 per ray: on 284.off, 4-, 8- and 16-wide packets of a face's rays (same
/// origin) were no faster (the rays diverge across the interior; Embree traverses incoherent
/// packets ray by ray), and RTC_INTERSECT_CONTEXT_FLAG_COHERENT was about 40% slower.
void cast_face_rays(RTCScene scene, SdfIntersectContext& context, const float origin[3],
                    const std::vector<float>& directions, int num_rays, const VectorXd& ray_weights,
                    std::vector<double>& lengths, std::vector<double>& weights) {
  for (int r = 0; r < num_rays; ++r) {
    RTCRayHit rayhit;
    rayhit.ray.org_x = origin[0];
    rayhit.ray.org_y = origin[1];
    rayhit.ray.org_z = origin[2];
    rayhit.ray.dir_x = directions[3 * r];
    rayhit.ray.dir_y = directions[3 * r + 1];
    rayhit.ray.dir_z = directions[3 * r + 2];
    rayhit.ray.tnear = kRayNear;
    rayhit.ray.tfar = std::numeric_limits<float>::infinity();
    rayhit.ray.time = 0.0f;
    rayhit.ray.mask = ~0u;
    rayhit.ray.id = static_cast<unsigned>(r);
    rayhit.ray.flags = 0;
    rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rayhit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &context.embree, &rayhit);
    if (rayhit.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
      lengths.push_back(rayhit.ray.tfar);
      weights.push_back(ray_weights(r));
    }
  }
}

/// Median, population standard deviation and the 1/angle-weighted mean of the rays kept by the
/// outlier filter (Shapira et al. 2008: rays outside one standard deviation of the median are
/// dropped). `lengths` and `weights` are the valid rays of one face; `scratch` is reused.
double filtered_weighted_mean(const std::vector<double>& lengths,
                              const std::vector<double>& weights, double deviations,
                              std::vector<double>& scratch) {
  const std::size_t n = lengths.size();
  scratch.assign(lengths.begin(), lengths.end());
  const std::size_t mid = n / 2;
  std::nth_element(scratch.begin(), scratch.begin() + mid, scratch.end());
  double median = scratch[mid];
  if (n % 2 == 0)
    median = 0.5 * (median + *std::max_element(scratch.begin(), scratch.begin() + mid));

  double mean = 0.0;
  for (double l : lengths) mean += l;
  mean /= static_cast<double>(n);
  double variance = 0.0;
  for (double l : lengths) variance += (l - mean) * (l - mean);
  const double band = deviations * std::sqrt(variance / static_cast<double>(n));

  double weighted_sum = 0.0, weight_sum = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    if (std::abs(lengths[i] - median) <= band) {
      weighted_sum += weights[i] * lengths[i];
      weight_sum += weights[i];
    }
  // With a band narrower than the gap between the two middle lengths nothing survives; the
  // median is then the robust value the filter was after.
  return weight_sum > 0.0 ? weighted_sum / weight_sum : median;
}

}  // namespace

MatrixX3d shape_diameter_ray_directions(const ShapeDiameterOptions& options) {
  validate(options);
  const std::vector<PatternRay> rays = ray_pattern(options);
  MatrixX3d d(static_cast<Eigen::Index>(rays.size()), 3);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    d(r, 0) = std::sin(rays[i].polar) * std::cos(rays[i].azimuth);
    d(r, 1) = std::sin(rays[i].polar) * std::sin(rays[i].azimuth);
    d(r, 2) = std::cos(rays[i].polar);
  }
  return d;
}

VectorXd shape_diameter_ray_weights(const ShapeDiameterOptions& options) {
  validate(options);
  const std::vector<double> w = pattern_weights(ray_pattern(options), options);
  return Eigen::Map<const VectorXd>(w.data(), static_cast<Eigen::Index>(w.size()));
}

ShapeDiameter shape_diameter(const Mesh& mesh, const ShapeDiameterOptions& options,
                             Progress* progress) {
  validate(options);
  begin_stage(progress, "shape_diameter", mesh.num_faces());
  const MatrixX3d local_directions = shape_diameter_ray_directions(options);
  const VectorXd ray_weights = shape_diameter_ray_weights(options);
  const int num_rays = static_cast<int>(local_directions.rows());
  const int nf = mesh.num_faces(), nv = mesh.num_vertices();
  const MatrixX3d& V = mesh.normalized_positions();
  const MatrixX3i& F = mesh.faces();
  const MatrixX3d& N = mesh.face_normals();
  const VectorXd& area = mesh.face_areas();

  EmbreeDevice device;
  if (rtcGetDeviceProperty(device.get(), RTC_DEVICE_PROPERTY_FILTER_FUNCTION_SUPPORTED) == 0)
    throw ComputationError(
        "shape_diameter: this Embree build has no filter-function support, which is needed to "
        "skip hits on faces that face away from the ray");
  EmbreeScene scene(rtcNewScene(device.get()));
  device.check("rtcNewScene");
  // Robust traversal: rays of the test shapes and of CAD-like meshes often pass exactly through
  // edges and vertices, where the fast mode may let a ray slip between two triangles.
  rtcSetSceneFlags(scene.get(), RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene.get(), RTC_BUILD_QUALITY_HIGH);
  {
    EmbreeGeometry geometry(rtcNewGeometry(device.get(), RTC_GEOMETRY_TYPE_TRIANGLE));
    device.check("rtcNewGeometry");
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
        geometry.get(), RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
    auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geometry.get(), RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nf));
    device.check("rtcSetNewGeometryBuffer");
    if (vertices == nullptr || indices == nullptr)
      throw ComputationError("shape_diameter: Embree could not allocate the geometry buffers");
    for (int v = 0; v < nv; ++v)
      for (int k = 0; k < 3; ++k) vertices[3 * v + k] = static_cast<float>(V(v, k));
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) indices[3 * f + k] = static_cast<unsigned>(F(f, k));
    rtcSetGeometryIntersectFilterFunction(geometry.get(), keep_inner_side_hits);
    rtcCommitGeometry(geometry.get());
    rtcAttachGeometry(scene.get(), geometry.get());
    device.check("building the Embree geometry");
  }  // the scene keeps its own reference to the geometry
  rtcCommitScene(scene.get());
  device.check("rtcCommitScene");

  // Per face, in normalised units: the filtered, weighted mean ray length.
  VectorXd face_sdf = VectorXd::Zero(nf);
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1> has_hit =
      Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1>::Zero(nf);
  const std::vector<int>& face_order = mesh.spatial_face_order();
  tbb::parallel_for(tbb::blocked_range<int>(0, nf, 64), [&](const tbb::blocked_range<int>& range) {
    SdfIntersectContext context;
    rtcInitIntersectContext(&context.embree);
    std::vector<double> lengths, weights, scratch;
    std::vector<float> directions(3 * static_cast<std::size_t>(num_rays));
    lengths.reserve(num_rays);
    weights.reserve(num_rays);
    for (int i = range.begin(); i != range.end(); ++i) {
      // Faces in spatial order: consecutive faces' rays traverse the same BVH nodes, which
      // stay in cache (on a subdivided 100k-vertex mesh 40% faster than input order).
      const int f = face_order[i];
      if (!(area(f) > 0.0)) continue;  // no normal, no cone: left to the fallback
      const Eigen::Vector3d p0 = V.row(F(f, 0)), p1 = V.row(F(f, 1)), p2 = V.row(F(f, 2));
      const Eigen::Vector3d origin = (p0 + p1 + p2) / 3.0;
      const Eigen::Vector3d axis = -N.row(f).transpose();  // inward normal
      // The face frame is built from the face itself (first edge), not from world axes, so the
      // pattern turns with the mesh and the SDF is invariant under rotation up to round-off.
      const Eigen::Vector3d edge = p1 - p0;
      const Eigen::Vector3d tangent = (edge - edge.dot(axis) * axis).normalized();
      const Eigen::Vector3d bitangent = axis.cross(tangent);
      context.origin_face = static_cast<unsigned>(f);
      lengths.clear();
      weights.clear();
      float origin_f[3] = {static_cast<float>(origin.x()), static_cast<float>(origin.y()),
                           static_cast<float>(origin.z())};
      for (int r = 0; r < num_rays; ++r) {
        const Eigen::Vector3d dir = local_directions(r, 0) * tangent +
                                    local_directions(r, 1) * bitangent +
                                    local_directions(r, 2) * axis;
        for (int k = 0; k < 3; ++k) directions[3 * r + k] = static_cast<float>(dir(k));
      }
      cast_face_rays(scene.get(), context, origin_f, directions, num_rays, ray_weights, lengths,
                     weights);
      if (lengths.empty()) continue;
      face_sdf(f) = filtered_weighted_mean(lengths, weights, options.outlier_deviations, scratch);
      has_hit(f) = 1;
    }
    advance_stage(progress, range.size());
  }, tbb::simple_partitioner());  // chunks of at most 64 faces: a cancel is seen within ms
  device.check("casting rays");

  // Faces without a valid hit (holes, open sheets, zero area) take the area-weighted mean of the
  // faces that have one, so they neither stand out as thin nor produce NaN.
  double hit_area = 0.0, hit_weighted = 0.0;
  for (int f = 0; f < nf; ++f)
    if (has_hit(f)) {
      hit_area += area(f);
      hit_weighted += area(f) * face_sdf(f);
    }
  const double fallback = hit_area > 0.0 ? hit_weighted / hit_area : 0.0;
  for (int f = 0; f < nf; ++f)
    if (!has_hit(f)) face_sdf(f) = fallback;

  // Vertices: area-weighted mean of their faces (SPEC 2). A vertex whose faces all have zero
  // area takes their plain mean; a vertex in no face takes the mesh-wide fallback.
  VectorXd weighted = VectorXd::Zero(nv), weight = VectorXd::Zero(nv);
  VectorXd plain = VectorXd::Zero(nv), count = VectorXd::Zero(nv);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int v = F(f, k);
      weighted(v) += area(f) * face_sdf(f);
      weight(v) += area(f);
      plain(v) += face_sdf(f);
      count(v) += 1.0;
    }
  VectorXd vertex_sdf(nv);
  for (int v = 0; v < nv; ++v)
    vertex_sdf(v) = weight(v) > 0.0  ? weighted(v) / weight(v)
                    : count(v) > 0.0 ? plain(v) / count(v)
                                     : fallback;

  // Shapira et al. 2008 normalisation: log(alpha (s - min)/(max - min) + 1) / log(alpha + 1).
  ShapeDiameter result;
  result.vertex_normalized.resize(nv);
  const double lo = vertex_sdf.minCoeff(), hi = vertex_sdf.maxCoeff();
  const double alpha = options.normalization_alpha;
  if (hi - lo <= kConstantFieldRange) {
    result.vertex_normalized.setConstant(kConstantFieldNormalized);
  } else {
    const double log_norm = std::log1p(alpha);
    for (int v = 0; v < nv; ++v)
      result.vertex_normalized(v) =
          std::clamp(std::log1p(alpha * (vertex_sdf(v) - lo) / (hi - lo)) / log_norm, 0.0, 1.0);
  }
  result.face_raw = face_sdf * mesh.scale();
  result.vertex_raw = vertex_sdf * mesh.scale();
  result.face_has_hit = std::move(has_hit);
  return result;
}

}  // namespace meshseg
