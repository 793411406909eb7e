// MatConvNet simplenn .mat files (MATLAB level 5, read by libmatio).
#include <filesystem>

#include "fuzz_util.hpp"
#include "nn/models.hpp"

namespace fs = std::filesystem;

using namespace ilnet;

ILNET_FUZZ_TARGET(matconvnet) {
  const fuzz::fs::path file = fuzz::scratch() / "model.mat";
  fuzz::write_bytes(file, fuzz::as_text(data, size));
  try {
    (void)nn::read_matconvnet_vggm(file);
  } catch (const Error& e) {
    fuzz::check_error(e, file);
  }
  return 0;
}
