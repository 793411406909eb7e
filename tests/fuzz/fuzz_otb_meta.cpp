// otb_meta.json (and, after a line "--attrs--", attrs.txt) of an OTB sequence
// folder with frames 1..5 and five ground-truth boxes.
#include <filesystem>

#include "fuzz_util.hpp"
#include "ilnet/data.hpp"

namespace fs = std::filesystem;

using namespace ilnet;

ILNET_FUZZ_TARGET(otb_meta) {
  const fs::path seq = fuzz::scratch() / "Seq";
  static const bool laid_out = [&] {
    for (int i = 1; i <= 5; ++i) fuzz::write_bytes(seq / "img" / ("000" + std::to_string(i) + ".jpg"), "");
    fuzz::write_bytes(seq / "groundtruth_rect.txt", "1,1,10,10\n2,2,10,10\n3,3,10,10\n4,4,10,10\n5,5,10,10\n");
    return true;
  }();
  (void)laid_out;
  const auto [meta, attrs] = fuzz::split_at(fuzz::as_text(data, size), "\n--attrs--\n");
  std::error_code ec;
  fs::remove(seq / "otb_meta.json", ec);
  fs::remove(seq / "attrs.txt", ec);
  if (!meta.empty()) fuzz::write_bytes(seq / "otb_meta.json", meta);
  if (!attrs.empty()) fuzz::write_bytes(seq / "attrs.txt", attrs);
  try {
    const Sequence s = load_otb_sequence(seq);
    if (s.frames.size() != s.groundtruth.size() || s.frames.empty())
      fuzz::violation("loaded a sequence whose frames and boxes do not match");
  } catch (const Error& e) {
    fuzz::check_error(e, seq);
  }
  return 0;
}
