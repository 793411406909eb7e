// TFLite flatbuffers; the output asked for is the tensor named like "out".
#include <filesystem>

#include "fuzz_util.hpp"
#include "graph_check.hpp"
#include "nn/models.hpp"

namespace fs = std::filesystem;

using namespace ilnet;

ILNET_FUZZ_TARGET(tflite) {
  const fuzz::fs::path file = fuzz::scratch() / "model.tflite";
  fuzz::write_bytes(file, fuzz::as_text(data, size));
  try {
    const nn::ImportedGraph g = nn::import_tflite(file, {"out"});
    fuzz::exercise_graph(g.graph, g.outputs);
  } catch (const Error& e) {
    fuzz::check_error(e, file);
  }
  return 0;
}
