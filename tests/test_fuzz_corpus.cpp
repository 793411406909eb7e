// Replays the committed fuzz corpora (tests/fuzz/corpus/<target>/: the seeds
// and every input the fuzzers found) through the fuzz targets' own checks, in
// the normal build: each input must parse or give one ilnet::Error line naming
// its file. scripts/fuzz.sh fuzzes from the same corpora with clang's
// sanitizers; this keeps the found inputs fixed without clang.
#include <algorithm>
#include <fstream>
#include <iterator>

#include "test_util.hpp"

namespace ilnet::fuzz {
int replay_box_file(const std::uint8_t* data, std::size_t size);
int replay_otb_meta(const std::uint8_t* data, std::size_t size);
int replay_toolkit_annotations(const std::uint8_t* data, std::size_t size);
int replay_tfjs(const std::uint8_t* data, std::size_t size);
int replay_tflite(const std::uint8_t* data, std::size_t size);
int replay_matconvnet(const std::uint8_t* data, std::size_t size);
int replay_eval_files(const std::uint8_t* data, std::size_t size);
int replay_dataset_files(const std::uint8_t* data, std::size_t size);
}  // namespace ilnet::fuzz

namespace {

namespace fs = std::filesystem;

void replay(const std::string& target, int (*run)(const std::uint8_t*, std::size_t)) {
  const fs::path dir = fs::path(ILNET_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / target;
  ASSERT_TRUE(fs::is_directory(dir)) << dir;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 2u) << dir;
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    try {
      run(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    } catch (const std::exception& e) {
      ADD_FAILURE() << f << ": " << e.what();
    }
  }
}

}  // namespace

TEST(FuzzCorpus, BoxFiles) { replay("fuzz_box_file", ilnet::fuzz::replay_box_file); }
TEST(FuzzCorpus, OtbMeta) { replay("fuzz_otb_meta", ilnet::fuzz::replay_otb_meta); }
TEST(FuzzCorpus, ToolkitAnnotations) { replay("fuzz_toolkit_annotations", ilnet::fuzz::replay_toolkit_annotations); }
TEST(FuzzCorpus, Tfjs) { replay("fuzz_tfjs", ilnet::fuzz::replay_tfjs); }
TEST(FuzzCorpus, Tflite) { replay("fuzz_tflite", ilnet::fuzz::replay_tflite); }
TEST(FuzzCorpus, MatConvNet) { replay("fuzz_matconvnet", ilnet::fuzz::replay_matconvnet); }
TEST(FuzzCorpus, EvalFiles) { replay("fuzz_eval_files", ilnet::fuzz::replay_eval_files); }
TEST(FuzzCorpus, DatasetFiles) { replay("fuzz_dataset_files", ilnet::fuzz::replay_dataset_files); }
