// libFuzzer target: the OFF reader (load_mesh_file on a .off file), then Mesh::from_arrays.
#include "fuzz_inputs.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  meshseg_fuzz::run_mesh_file(data, size, "off");
  return 0;
}
