// The toolkit's annotation layout: OTB_meta.json beside groundtruth/<Seq>/.
// The input is the meta file; after a line "--A--" comes sequence A's ground
// truth (else a fixed one), sequence B's is fixed.
#include <filesystem>

#include "fuzz_util.hpp"
#include "ilnet/data.hpp"

namespace fs = std::filesystem;

using namespace ilnet;

ILNET_FUZZ_TARGET(toolkit_annotations) {
  const fs::path root = fuzz::scratch() / "toolkit";
  static const bool laid_out = [&] {
    fuzz::write_bytes(root / "groundtruth" / "B" / "groundtruth_rect.txt", "1,1,10,10\n2,2,10,10\n3,3,10,10\n");
    return true;
  }();
  (void)laid_out;
  const auto [meta, gt] = fuzz::split_at(fuzz::as_text(data, size), "\n--A--\n");
  fuzz::write_bytes(root / "OTB_meta.json", meta);
  fuzz::write_bytes(root / "groundtruth" / "A" / "groundtruth_rect.txt",
                    gt.empty() ? std::string_view("1,1,10,10\n2,2,10,10\n3,3,10,10\n4,4,10,10\n") : gt);
  try {
    for (const Annotation& a : load_annotations(root))
      if (a.groundtruth.empty()) fuzz::violation("loaded an annotation without boxes");
  } catch (const Error& e) {
    fuzz::check_error(e, root);
  }
  return 0;
}
