// TrackingNet as its chunks unpack, one split a folder (TEST, TRAIN_0, ...):
// frames/<seq>/0.jpg, 1.jpg, ... and anno/<seq>.txt (TEST: the first frame's
// box only).
#include "ilnet/error.hpp"
#include "formats.hpp"
#include "frame_files.hpp"

namespace fs = std::filesystem;

namespace ilnet::formats {

bool is_trackingnet(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir / "anno", ec) && fs::is_directory(dir / "frames", ec);
}

std::vector<DatasetEntry> trackingnet_entries(const fs::path& dir) {
  const fs::path anno = dir / "anno", frames = dir / "frames";
  std::vector<DatasetEntry> out;
  for (const auto& entry : list_folder(anno)) {
    if (entry.path().extension() != ".txt" || !is_file(entry)) continue;
    const fs::path file = entry.path();
    const std::string name = file.stem().string();
    out.push_back({name, [=] {
                     std::error_code e;
                     if (!fs::is_directory(frames / name, e))
                       fail(file, "has no frame folder " + (frames / name).string());
                     Sequence seq;
                     seq.name = name;
                     seq.root = frames / name;
                     seq.start_frame = 0;
                     seq.frames = contiguous_frames(seq.root, "TrackingNet frames are 0.jpg, 1.jpg, ...");
                     read_sequence_groundtruth(seq, file, true);
                     return seq;
                   }});
  }
  return out;
}

}  // namespace ilnet::formats
