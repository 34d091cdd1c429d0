// Inputs found while fuzzing (issue 18; fuzz/, scripts/fuzz.sh), each the smallest that showed
// the bug, with the behaviour the fix gives.
#include "expect_invalid.h"
#include "meshseg/mesh_io.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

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
