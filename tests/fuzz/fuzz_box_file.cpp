// Box files (ground truth, results, VOT polygons) and --init text.
#include <filesystem>

#include "fuzz_util.hpp"
#include "ilnet/data.hpp"

namespace fs = std::filesystem;

using namespace ilnet;

ILNET_FUZZ_TARGET(box_file) {
  const std::string text(fuzz::as_text(data, size));
  const fs::path file = fuzz::scratch() / "groundtruth_rect.txt";
  fuzz::write_bytes(file, text);
  try {
    for (const Box& b : read_box_file(file)) (void)format_box(b);
  } catch (const Error& e) {
    fuzz::check_error(e, file);
  }
  try {
    (void)format_box(parse_box(text.substr(0, text.find('\n')), "--init"));
  } catch (const Error& e) {
    fuzz::check_error(e, "--init");
  }
  return 0;
}
