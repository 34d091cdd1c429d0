#pragma once
/// \file fuzz_inputs.h
/// \brief What each fuzz target does with its bytes, shared by the libFuzzer targets
/// (fuzz/fuzz_<name>.cpp) and the corpus replay test (tests/native/test_fuzz_corpus.cpp), which
/// runs the committed corpus through the normal build.
///
/// A target returns normally when the input was accepted or refused with InvalidInput (the
/// documented error). Anything else escapes: another exception, a broken output invariant
/// (std::abort), or what ASan/UBSan catch.

#include "meshseg/errors.h"
#include "meshseg/ground_truth.h"
#include "meshseg/mesh.h"
#include "meshseg/mesh_io.h"
#include "meshseg/rig.h"
#include "meshseg/segmentation.h"
#include "meshseg/skeleton.h"
#include "meshseg/skeleton_pipeline.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

namespace meshseg_fuzz {

using namespace meshseg;

/// A broken invariant of a result: a finding, reported like a crash.
inline void require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "fuzz: invariant broken: %s\n", what);
    std::abort();
  }
}

/// The readers take a path: the bytes go to a file in memory (/dev/shm when it exists), one
/// per process, so parallel runs do not collide.
inline std::string write_input_file(const uint8_t* data, size_t size, const std::string& ext) {
  static const std::string dir = [] {
    const char* base = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    return std::string(base);
  }();
  const std::string path =
      dir + "/meshseg_fuzz_" + std::to_string(getpid()) + "." + ext;
  FILE* f = std::fopen(path.c_str(), "wb");
  require(f != nullptr, "cannot write the fuzz input file");
  if (size) std::fwrite(data, 1, size, f);
  std::fclose(f);
  return path;
}

/// load_mesh_file on the bytes as a .off/.obj/.ply file, then Mesh::from_arrays on what it read.
inline void run_mesh_file(const uint8_t* data, size_t size, const std::string& ext) {
  const std::string path = write_input_file(data, size, ext);
  LoadedMesh loaded;
  try {
    loaded = load_mesh_file(path);
  } catch (const InvalidInput&) {
    return;
  }
  require(loaded.F.rows() == loaded.face_source.size(), "face_source has one entry per face");
  for (Eigen::Index f = 0; f < loaded.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      require(loaded.F(f, k) >= 0 && loaded.F(f, k) < loaded.V.rows(), "index in range");
  try {
    const Mesh mesh = Mesh::from_arrays(loaded.V, loaded.F);
    require(mesh.num_faces() == loaded.F.rows(), "every face is added");
  } catch (const InvalidInput&) {
  }
}

/// read_label_file and read_face_labels on the bytes as a label file.
inline void run_labels(const uint8_t* data, size_t size) {
  const std::string path = write_input_file(data, size, "seg");
  VectorXi labels;
  try {
    labels = read_label_file(path);
  } catch (const InvalidInput&) {
    return;
  }
  try {
    const VectorXi again = read_face_labels(path, static_cast<int>(labels.size()));
    require(again == labels, "read_face_labels reads what read_label_file reads");
  } catch (const InvalidInput&) {
    require(false, "read_face_labels refuses the count read_label_file found");
  }
  try {
    read_face_labels(path, static_cast<int>(labels.size()) + 1);
    require(false, "read_face_labels accepts a wrong count");
  } catch (const InvalidInput&) {
  }
}

/// Reads the fuzz bytes front to back; zeros once they run out.
class Bytes {
 public:
  Bytes(const uint8_t* data, size_t size) : p_(data), n_(size) {}
  bool empty() const { return n_ == 0; }
  uint8_t byte() {
    if (n_ == 0) return 0;
    --n_;
    return *p_++;
  }
  double raw_double() {
    uint64_t bits = 0;
    for (int k = 0; k < 8; ++k) bits = (bits << 8) | byte();
    double value;
    std::memcpy(&value, &bits, sizeof value);
    return value;
  }
  /// In [-1, 1]; 0 for the byte 128.
  double unit() { return std::max(-1.0, (static_cast<int>(byte()) - 128) / 127.0); }

 private:
  const uint8_t* p_;
  size_t n_;
};

struct Arrays {
  MatrixX3d V;
  MatrixX3i F;
};

/// A small triangle mesh from the bytes: a random soup, an open strip, a grid patch, a closed
/// tube or one triangle; vertices perturbed, collapsed onto others (duplicates, zero-area
/// faces), flattened (slivers) or, rarely, raw doubles (NaN, inf, denormals); faces flipped,
/// dropped or given out-of-range indices; the whole scaled by 1e-30 .. 1e15.
inline Arrays arrays_from_bytes(Bytes& in) {
  static const double kScales[] = {1.0, 1e-30, 1e15, 1e-8, 1e8, 3.7, 1e-300, 1e300};
  const uint8_t shape = in.byte() % 5;
  const double scale = kScales[in.byte() % 8];
  std::vector<Eigen::RowVector3d> V;
  std::vector<Eigen::Vector3i> F;
  const int a = 1 + in.byte() % 8, b = 1 + in.byte() % 6;
  switch (shape) {
    case 0: {  // soup
      const int nv = 1 + in.byte() % 20, nf = in.byte() % 24;
      for (int i = 0; i < nv; ++i)
        V.emplace_back(in.byte() % 5 - 2.0, in.byte() % 5 - 2.0, in.byte() % 5 - 2.0);
      for (int f = 0; f < nf; ++f) F.emplace_back(in.byte() % nv, in.byte() % nv, in.byte() % nv);
      break;
    }
    case 1:    // open strip: a by 1 quads
    case 2: {  // grid patch: a by b quads
      const int rows = shape == 1 ? 1 : b;
      for (int j = 0; j <= rows; ++j)
        for (int i = 0; i <= a; ++i) V.emplace_back(i, j, 0.0);
      for (int j = 0; j < rows; ++j)
        for (int i = 0; i < a; ++i) {
          const int v = j * (a + 1) + i;
          F.emplace_back(v, v + 1, v + a + 2);
          F.emplace_back(v, v + a + 2, v + a + 1);
        }
      break;
    }
    case 3: {  // closed tube: (a + 2) around, b rings, capped by two apex vertices
      const int around = a + 2;
      for (int j = 0; j < b + 1; ++j)
        for (int i = 0; i < around; ++i) {
          const double t = 2.0 * M_PI * i / around;
          V.emplace_back(std::cos(t), std::sin(t), j);
        }
      const int bottom = static_cast<int>(V.size());
      V.emplace_back(0, 0, -1);
      V.emplace_back(0, 0, b + 1.0);
      for (int j = 0; j < b; ++j)
        for (int i = 0; i < around; ++i) {
          const int v = j * around + i, w = j * around + (i + 1) % around;
          F.emplace_back(v, w, w + around);
          F.emplace_back(v, w + around, v + around);
        }
      for (int i = 0; i < around; ++i) {
        F.emplace_back(bottom, (i + 1) % around, i);
        F.emplace_back(bottom + 1, b * around + i, b * around + (i + 1) % around);
      }
      break;
    }
    default:  // one triangle
      V.emplace_back(0, 0, 0);
      V.emplace_back(1, 0, 0);
      V.emplace_back(0, 1, 0);
      F.emplace_back(0, 1, 2);
  }
  const int nv = static_cast<int>(V.size());
  for (auto& v : V) {
    const uint8_t kind = in.byte();
    if (kind < 160) {
      if (kind % 4)  // 0: unchanged, reads nothing more
        v += 0.2 * Eigen::RowVector3d(in.unit(), in.unit(), in.unit()) * (kind % 4) / 3.0;
    } else if (kind < 200) {
      v = V[in.byte() % nv];  // duplicate position: zero-area faces
    } else if (kind < 230) {
      v(kind % 3) = 0.0;  // flattened: slivers
    } else if (kind < 250) {
      v *= 1e-9;  // nearly collapsed onto the origin
    } else if (kind == 250) {
      v(0) = in.raw_double();
    }
  }
  for (auto& f : F) {
    const uint8_t kind = in.byte();
    if (kind >= 240 && kind < 248) std::swap(f(1), f(2));  // flipped
    if (kind == 248) f(0) = -1;
    if (kind == 249) f(1) = nv;
    if (kind == 250) f(2) = f(0);
    if (kind >= 251) f(0) = -2;  // marks a dropped face
  }
  Arrays out;
  out.V.resize(nv, 3);
  for (int i = 0; i < nv; ++i) out.V.row(i) = V[i] * scale;
  int nf = 0;
  for (const auto& f : F) nf += f(0) != -2;
  out.F.resize(nf, 3);
  int row = 0;
  for (const auto& f : F)
    if (f(0) != -2) out.F.row(row++) = f.transpose();
  return out;
}

inline void run_mesh(const uint8_t* data, size_t size) {
  Bytes in(data, size);
  const Arrays arrays = arrays_from_bytes(in);
  try {
    const Mesh mesh = Mesh::from_arrays(arrays.V, arrays.F);
    require(mesh.num_vertices() == arrays.V.rows() && mesh.num_faces() == arrays.F.rows(),
            "the mesh keeps every vertex and face");
    require(std::isfinite(mesh.scale()) && mesh.scale() > 0.0, "finite positive scale");
    require(mesh.edges().rows() == mesh.num_edges(), "one row per edge");
    for (int e = 0; e < mesh.num_edges(); ++e) {
      require(mesh.edges()(e, 0) < mesh.edges()(e, 1), "edge ends ordered");
      const auto [f0, f1] = mesh.edge_faces(e);
      require(f0 >= 0 && f0 < mesh.num_faces() && f1 < mesh.num_faces(), "edge faces in range");
      require((f1 < 0) == mesh.is_boundary_edge(e), "a boundary edge has one face");
    }
    for (Eigen::Index i = 0; i < mesh.normalized_positions().size(); ++i)
      require(std::isfinite(mesh.normalized_positions().data()[i]), "finite normalised positions");
    for (Eigen::Index i = 0; i < mesh.face_areas().size(); ++i)
      require(std::isfinite(mesh.face_areas()(i)) && mesh.face_areas()(i) >= 0.0,
              "finite face areas");
    require(static_cast<int>(mesh.adjacency_offsets().size()) == mesh.num_vertices() + 1,
            "adjacency offsets");
  } catch (const InvalidInput&) {
  }
}

/// H per edge: a smooth function of the height, so that there are bands of interest edges to
/// thin and close, plus noise from the bytes on the first `noisy` edges, clamped to [-1, 1].
inline VectorXd edge_function(const Mesh& mesh, Bytes& in) {
  VectorXd H(mesh.num_edges());
  const auto& Vn = mesh.normalized_positions();
  const double frequency = 2.0 * (1 + in.byte() % 8), phase = M_PI * in.unit();
  const int noisy = in.byte();
  for (int e = 0; e < mesh.num_edges(); ++e) {
    const double z = 0.5 * (Vn(mesh.edges()(e, 0), 2) + Vn(mesh.edges()(e, 1), 2));
    const double noise = e < noisy ? in.unit() : 0.0;
    H(e) = std::clamp(std::cos(frequency * z + phase) + noise, -1.0, 1.0);
  }
  return H;
}

inline void check_labels(const Mesh& mesh, const Labels& labels) {
  require(labels.face_labels.size() == mesh.num_faces(), "one label per face");
  require(labels.vertex_labels.size() == mesh.num_vertices(), "one label per vertex");
  for (Eigen::Index f = 0; f < labels.face_labels.size(); ++f)
    require(labels.face_labels(f) >= 0 && labels.face_labels(f) < labels.num_segments,
            "face label in range");
  for (Eigen::Index v = 0; v < labels.vertex_labels.size(); ++v)
    require(labels.vertex_labels(v) >= -1 && labels.vertex_labels(v) < labels.num_segments,
            "vertex label in range");
}

/// A mesh and H from the bytes, then segment() with options from the bytes (few levels, so that
/// one input stays fast).
inline bool segment_from_bytes(Bytes& in, std::optional<Mesh>& mesh_out, Segmentation& out) {
  const Arrays arrays = arrays_from_bytes(in);
  try {
    mesh_out.emplace(Mesh::from_arrays(arrays.V, arrays.F));
  } catch (const InvalidInput&) {
    return false;
  }
  const Mesh& mesh = *mesh_out;
  SegmentationOptions options;
  const uint8_t flags = in.byte();
  options.use_snake = flags & 1;
  options.levels = 1 + (flags >> 1) % 3;
  options.threshold = 0.5 * in.unit();
  const uint8_t rules = in.byte();  // the switches of the pipeline, one bit each
  options.keep_convex_loops = rules & 1;
  options.thesis_pipeline = rules & 2;
  std::vector<EdgeSet> user_regions;
  if (flags & 0x40) {
    EdgeSet region;
    const int n = 1 + in.byte() % 6;
    for (int k = 0; k < n; ++k) region.push_back(in.byte() % (mesh.num_edges() + 1));
    user_regions.push_back(region);  // the last edge may be out of range: InvalidInput
  }
  const VectorXd H = edge_function(mesh, in);
  try {
    out = segment(mesh, H, options, user_regions);
  } catch (const InvalidInput&) {
    return false;
  }
  check_labels(mesh, out.labels);
  if (std::getenv("MESHSEG_FUZZ_VERBOSE"))  // to see what the seeds reach
    std::fprintf(stderr, "segment: %d vertices, %d faces, %d regions, %zu loops, %d segments\n",
                 mesh.num_vertices(), mesh.num_faces(), out.num_regions,
                 out.boundary_loops.size(), out.labels.num_segments);
  for (const auto& loop : out.boundary_loops)
    for (const int v : loop) require(v >= 0 && v < mesh.num_vertices(), "loop vertex in range");
  return true;
}

inline void run_segment(const uint8_t* data, size_t size) {
  Bytes in(data, size);
  std::optional<Mesh> mesh;
  Segmentation segmentation;
  segment_from_bytes(in, mesh, segmentation);
}

/// segment(), then the skeleton pipeline of the Python binding (merge, split, merge,
/// kinematic_skeleton, fit_rig) on 1-3 frames: the reference and copies with parts moved.
inline void run_skeleton(const uint8_t* data, size_t size) {
  Bytes in(data, size);
  std::optional<Mesh> mesh_storage;
  Segmentation segmentation;
  if (!segment_from_bytes(in, mesh_storage, segmentation)) return;
  const Mesh& mesh = *mesh_storage;
  const int K = 1 + in.byte() % 3, nv = mesh.num_vertices();
  FrameMatrix frames(K, 3 * nv);
  for (int v = 0; v < nv; ++v)
    for (int c = 0; c < 3; ++c) frames(0, 3 * v + c) = mesh.positions()(v, c);
  for (int k = 1; k < K; ++k) {
    const double angle = in.unit() * M_PI, shift = in.unit();
    const uint8_t mode = in.byte();
    for (int v = 0; v < nv; ++v) {
      Eigen::RowVector3d p = mesh.positions().row(v);
      const int label = segmentation.labels.vertex_labels(v);
      if (mode % 3 == 0 && label % 2 == 1) {  // odd segments rotate about z
        p = Eigen::RowVector3d(std::cos(angle) * p(0) - std::sin(angle) * p(1),
                               std::sin(angle) * p(0) + std::cos(angle) * p(1), p(2));
      } else if (mode % 3 == 1) {  // a bend growing with the height
        p(0) += shift * p(2) * p(2);
      } else if (label > 0) {
        p(2) += shift * label;
      }
      for (int c = 0; c < 3; ++c) frames(k, 3 * v + c) = p(c);
    }
  }
  SkeletonPipelineOptions options;
  options.merge.rigid_tolerance = (in.byte() % 3) * 0.004;
  options.refine_rig = in.byte() & 1;
  try {
    const SkeletonPipelineResult r = skeleton_pipeline(
        mesh, frames, segmentation.labels.face_labels, segmentation.boundary_loops, options);
    check_labels(mesh, r.labels);
    const KinematicSkeleton& skeleton = r.skeleton;
    require(skeleton.C.rows() == skeleton.num_joints + skeleton.num_segments, "C rows");
    require(skeleton.P.size() == skeleton.BE.rows(), "one parent per bone");
    for (Eigen::Index i = 0; i < skeleton.BE.size(); ++i)
      require(skeleton.BE.data()[i] >= 0 && skeleton.BE.data()[i] < skeleton.C.rows(),
              "bone ends in range");
  } catch (const InvalidInput&) {
  }
}

}  // namespace meshseg_fuzz
