// Times the feature stages on one mesh: bench_features MESH [repeats]
// Prints the median seconds of each stage, of the SDF alone, and of all 33 features, one
// "name value" pair a line, so bench/run_feature_bench.py can read them.
#include "meshseg/edge_features.h"
#include "meshseg/errors.h"
#include "meshseg/mesh_io.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace {

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s MESH [repeats]\n", argv[0]);
    return 2;
  }
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  try {
    const auto loaded = meshseg::load_mesh_file(argv[1]);
    std::map<std::string, std::vector<double>> stage_seconds;
    std::vector<double> total, sdf_alone;
    for (int r = 0; r < repeats; ++r) {
      const auto start = std::chrono::steady_clock::now();
      const meshseg::Mesh mesh = meshseg::Mesh::from_arrays(loaded.V, loaded.F);
      const auto after_mesh = std::chrono::steady_clock::now();
      const auto features = meshseg::edge_features(mesh, {});
      const auto end = std::chrono::steady_clock::now();
      total.push_back(std::chrono::duration<double>(end - start).count());
      stage_seconds["mesh_build"].push_back(
          std::chrono::duration<double>(after_mesh - start).count());
      for (const auto& [stage, seconds] : features.seconds) stage_seconds[stage].push_back(seconds);
      const auto sdf_start = std::chrono::steady_clock::now();
      meshseg::shape_diameter(mesh, {});
      sdf_alone.push_back(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - sdf_start).count());
    }
    std::printf("vertices %lld\nfaces %lld\nrepeats %d\n", static_cast<long long>(loaded.V.rows()),
                static_cast<long long>(loaded.F.rows()), repeats);
    for (const auto& [stage, seconds] : stage_seconds)
      std::printf("stage_%s_seconds_median %.4f\n", stage.c_str(), median(seconds));
    std::printf("meshseg_sdf_seconds_median %.4f\n", median(sdf_alone));
    std::printf("features_total_seconds_median %.4f\n", median(total));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_features: %s\n", e.what());
    return 1;
  }
  return 0;
}
