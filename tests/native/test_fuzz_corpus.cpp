// The committed fuzz seed corpus (fuzz/corpus/<target>/) replayed through the C++ targets'
// code (fuzz/fuzz_inputs.h) in the normal build: an input that once crashed, or whose output
// broke an invariant, fails here without clang or libFuzzer.
#include "../../fuzz/fuzz_inputs.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

namespace {

namespace fs = std::filesystem;

const fs::path kCorpus = fs::path(__FILE__).parent_path() / ".." / ".." / "fuzz" / "corpus";

std::vector<std::pair<std::string, std::vector<uint8_t>>> inputs(const std::string& target) {
  std::vector<std::pair<std::string, std::vector<uint8_t>>> out;
  for (const auto& entry : fs::directory_iterator(kCorpus / target)) {
    std::ifstream in(entry.path(), std::ios::binary);
    out.emplace_back(entry.path().filename().string(),
                     std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {}));
  }
  return out;
}

void replay(const std::string& target, void (*run)(const uint8_t*, size_t)) {
  const auto files = inputs(target);
  ASSERT_FALSE(files.empty()) << "no seeds in " << (kCorpus / target);
  for (const auto& [name, bytes] : files) {
    SCOPED_TRACE(target + "/" + name);
    EXPECT_NO_THROW(run(bytes.data(), bytes.size()));
  }
}

void off(const uint8_t* d, size_t n) { meshseg_fuzz::run_mesh_file(d, n, "off"); }
void obj(const uint8_t* d, size_t n) { meshseg_fuzz::run_mesh_file(d, n, "obj"); }
void ply(const uint8_t* d, size_t n) { meshseg_fuzz::run_mesh_file(d, n, "ply"); }

TEST(FuzzCorpus, Off) { replay("off", off); }
TEST(FuzzCorpus, Obj) { replay("obj", obj); }
TEST(FuzzCorpus, Ply) { replay("ply", ply); }
TEST(FuzzCorpus, Labels) { replay("labels", meshseg_fuzz::run_labels); }
TEST(FuzzCorpus, Mesh) { replay("mesh", meshseg_fuzz::run_mesh); }
TEST(FuzzCorpus, Segment) { replay("segment", meshseg_fuzz::run_segment); }
TEST(FuzzCorpus, Skeleton) { replay("skeleton", meshseg_fuzz::run_skeleton); }

}  // namespace
