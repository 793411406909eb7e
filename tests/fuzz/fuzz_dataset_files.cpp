// The dataset layouts' own files: after lines "--labels--", "--config--" and
// "--meta--", a sequence list, a label file, UAV123's configSeqs.m and
// GOT-10k's meta_info.ini, each read by its reader against a tiny real
// layout of three frames.
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "data/formats.hpp"
#include "fuzz_util.hpp"

namespace fs = std::filesystem;

using namespace ilnet;

namespace {

// Three 4x4 frames, written once: data_seq/UAV123/v/00000{1,2,3}.jpg.
const fs::path& frames_dir() {
  static const fs::path dir = [] {
    const fs::path d = fuzz::scratch() / "frames";
    fs::create_directories(d);
    for (int i = 1; i <= 3; ++i) cv::imwrite((d / ("00000" + std::to_string(i) + ".jpg")).string(), cv::Mat(4, 4, CV_8UC3, cv::Scalar(i, i, i)));
    return d;
  }();
  return dir;
}

void link_frames(const fs::path& dir, int digits) {
  fs::create_directories(dir);
  for (int i = 1; i <= 3; ++i) {
    std::string name = std::to_string(i);
    name.insert(0, std::size_t(digits) - name.size(), '0');
    fs::create_symlink(frames_dir() / ("00000" + std::to_string(i) + ".jpg"), dir / (name + ".jpg"));
  }
}

template <class F>
void expect_clean(const fs::path& dir, F&& f) {
  try {
    f();
  } catch (const Error& e) {
    fuzz::check_error(e, dir);
  }
}

}  // namespace

ILNET_FUZZ_TARGET(dataset_files) {
  const fs::path dir = fuzz::scratch() / "dataset";
  std::error_code ec;
  fs::remove_all(dir, ec);
  const auto [list, rest1] = fuzz::split_at(fuzz::as_text(data, size), "\n--labels--\n");
  const auto [labels, rest2] = fuzz::split_at(rest1, "\n--config--\n");
  const auto [config, meta] = fuzz::split_at(rest2, "\n--meta--\n");

  fuzz::write_bytes(dir / "list.txt", list);
  expect_clean(dir, [&] {
    for (const auto& name : formats::read_name_list(dir / "list.txt"))
      if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..")
        fuzz::violation("a sequence list read into a name that is no folder name");
  });
  fuzz::write_bytes(dir / "labels.txt", labels);
  expect_clean(dir, [&] {
    for (int v : formats::read_labels(dir / "labels.txt", 3, 8))
      if (v < 0 || v > 8) fuzz::violation("a label outside 0..8 was accepted");
  });

  // UAV123: a part (p) of video v whose range configSeqs.m gives.
  const fs::path uav = dir / "uav";
  link_frames(uav / "data_seq" / "UAV123" / "v", 6);
  fuzz::write_bytes(uav / "anno" / "UAV123" / "p.txt", "1,1,2,2\n1,1,2,2\n");
  fuzz::write_bytes(uav / "configSeqs.m", config);
  expect_clean(dir, [&] {
    for (const auto& seq : load_dataset(uav, {}, DatasetFormat::kUav123))
      if (seq.frames.size() != seq.groundtruth.size()) fuzz::violation("a UAV123 part with frames and boxes of different counts");
  });

  // GOT-10k: meta_info.ini.
  const fs::path got = dir / "got" / "GOT-10k_Val_000001";
  link_frames(got, 8);
  fuzz::write_bytes(got / "groundtruth.txt", "1,1,2,2\n1,1,2,2\n1,1,2,2\n");
  fuzz::write_bytes(got / "meta_info.ini", meta);
  expect_clean(dir, [&] {
    for (const auto& seq : load_dataset(dir / "got", {}, DatasetFormat::kGot10k))
      if (seq.width < 0 || seq.height < 0 || (seq.width == 0) != (seq.height == 0))
        fuzz::violation("a GOT-10k resolution read half or negative");
  });
  return 0;
}
