// Inputs found while fuzzing (issue 18; fuzz/, scripts/fuzz.sh), each the smallest that showed
// the bug, with the behaviour the fix gives.
#include "expect_invalid.h"
#include "meshseg/mesh.h"
#include "meshseg/mesh_io.h"

#include <OpenMesh/Core/System/omstream.hh>

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace {

std::string write_file(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("meshseg_fuzz_regression_" + std::to_string(getpid()) + "_" + name);
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

const char* kTwoFaceElements =
    "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\n"
    "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0\n1 0 0\n0 1 0\n5 5 5\n6 5 5\n5 6 5\n3 0 1 2\n3 3 4 5\n";

// The second face element's indices were appended to the first one's polygons: the two
// triangles were read as one hexagon, fan-triangulated into four triangles.
TEST(FuzzRegressions, PlyWithTwoFaceElementsIsRefused) {
  const std::string path = write_file("two_faces.ply", kTwoFaceElements);
  const std::string message =
      meshseg::test::invalid_input_message([&] { meshseg::load_mesh_file(path); });
  EXPECT_NE(message.find("second 'face' element"), std::string::npos) << message;
  std::filesystem::remove(path);
}

// A second vertex element replaced the first one's positions.
TEST(FuzzRegressions, PlyWithTwoVertexElementsIsRefused) {
  const std::string path = write_file(
      "two_vertex.ply",
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n7 7 7\n8 7 7\n7 8 7\n3 0 1 2\n");
  const std::string message =
      meshseg::test::invalid_input_message([&] { meshseg::load_mesh_file(path); });
  EXPECT_NE(message.find("second 'vertex' element"), std::string::npos) << message;
  std::filesystem::remove(path);
}

}  // namespace

// Found by ThreadSanitizer (scripts/test_sanitize.sh --thread, tests/python/test_concurrency.py):
// Mesh::from_arrays silenced OpenMesh's error stream (one for the process) and turned it back on
// without a guard, so meshes built on several threads raced on it and one thread could turn it
// back on while another was adding faces. Now counted: the stream is on again once every thread
// is done, and off while any is building.
TEST(FuzzRegressions, MeshesBuiltOnSeveralThreadsShareOpenMeshsSilence) {
  meshseg::MatrixX3d V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  meshseg::MatrixX3i F(3, 3);
  F << 0, 1, 2, 0, 1, 2, 0, 2, 3;  // the second face repeats the first: refused by OpenMesh
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 200; ++i) EXPECT_THROW(meshseg::Mesh::from_arrays(V, F), meshseg::InvalidInput);
    });
  for (auto& thread : threads) thread.join();
  EXPECT_TRUE(omerr().is_enabled());
}
