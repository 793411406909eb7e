// tfjs graph models: the input is model.json, then after a line "--shard--"
// the bytes of its one weight shard, weights.bin. The output asked for is the
// node ending in "out".
#include <filesystem>

#include "fuzz_util.hpp"
#include "graph_check.hpp"
#include "nn/models.hpp"

namespace fs = std::filesystem;

using namespace ilnet;

ILNET_FUZZ_TARGET(tfjs) {
  const fuzz::fs::path dir = fuzz::scratch() / "tfjs";
  const auto [model, shard] = fuzz::split_at(fuzz::as_text(data, size), "\n--shard--\n");
  fuzz::write_bytes(dir / "model.json", model);
  fuzz::write_bytes(dir / "weights.bin", shard);
  try {
    const nn::ImportedGraph g = nn::import_tfjs(dir / "model.json", {"out"});
    fuzz::exercise_graph(g.graph, g.outputs);
  } catch (const Error& e) {
    fuzz::check_error(e, dir);
  }
  return 0;
}
