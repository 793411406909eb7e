#pragma once
// Inputs: box text files, the benchmarks' dataset layouts (OTB, UAV123,
// LaSOT, GOT-10k, TrackingNet, VOT), image folders, videos and cameras.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "ilnet/box.hpp"
#include "ilnet/output_files.hpp"

namespace ilnet {

// ---- box files ------------------------------------------------------------

// Reads a box file: one box a line, numbers separated by commas, tabs or
// spaces; 4 numbers are x,y,w,h and 8 numbers a VOT polygon, which becomes its
// axis-aligned bounding box. Numbers are decimal (no hex, no infinity) of
// at most 1e7 in magnitude; "NaN" is accepted (results of lost trackers). A
// leading UTF-8 byte order mark is skipped. The file is 1-based (OTB's
// convention); the boxes returned are 0-based (box.hpp). Trailing blank lines
// are ignored. Throws ilnet::Error "file:line: ..." on anything else, and on a
// missing, unreadable or empty file.
std::vector<Box> read_box_file(const std::filesystem::path& file);

// Parses "x,y,w,h" (commas, spaces or tabs), 1-based as box files write it,
// into a 0-based Box. Throws ilnet::Error naming `what`.
Box parse_box(const std::string& text, const std::string& what);

// ---- sequences ------------------------------------------------------------

// The dataset layouts read, each as its toolkit unpacks it (see
// load_dataset). Every one writes boxes 1-based as OTB does (GOT-10k's
// maintainers state it for theirs), so every reader takes x - 1, y - 1.
enum class DatasetFormat { kAuto, kOtb, kUav123, kLasot, kGot10k, kTrackingNet, kVot };

// "auto", "otb", "uav123", "lasot", "got10k", "trackingnet", "vot".
std::string format_name(DatasetFormat format);
// The inverse of format_name. Throws ilnet::Error listing the names.
DatasetFormat parse_dataset_format(const std::string& name);

// One tracking sequence: its frames (image files, or one video) and, when
// known, its ground truth and OTB attributes.
struct Sequence {
  std::string name;
  std::filesystem::path root;
  std::vector<std::filesystem::path> frames;         // image files in order; empty for a video
  std::filesystem::path video;                       // set for a video input
  std::vector<Box> groundtruth;         // one per frame
  std::filesystem::path groundtruth_file;
  std::vector<std::string> attributes;  // OTB attribute codes, e.g. "SV", "OCC"
  int start_frame = 1;                  // number of the first frame in the original numbering
  DatasetFormat format = DatasetFormat::kOtb;  // the layout it was read from; scoring follows its toolkit
  // Per frame, 1 where the dataset marks the target absent (LaSOT's full
  // occlusion or out of view, GOT-10k's absence or zero cover, a NaN box of
  // UAV123 or VOT); empty when it marks none.
  std::vector<std::uint8_t> absent;
  // False where the dataset gives the first frame's box only (the test splits
  // of GOT-10k and TrackingNet, scored by their servers): `groundtruth` then
  // holds that box and a NaN box for every later frame.
  bool scored = true;
  int width = 0, height = 0;            // frame size where the dataset states it (GOT-10k), else 0
};

// Sequence annotations without images: what scoring needs.
struct Annotation {
  std::string name;
  std::vector<Box> groundtruth;  // already cut to the scored frames
  std::filesystem::path groundtruth_file;
  std::vector<std::string> attributes;
  DatasetFormat format = DatasetFormat::kOtb;  // as Sequence
  std::vector<std::uint8_t> absent;
  bool scored = true;
  int width = 0, height = 0;
};

// A sequence's annotation (everything but its frames).
Annotation annotation_of(const Sequence& sequence);

// True if `dir` looks like an OTB sequence (has groundtruth_rect*.txt).
bool is_otb_sequence(const std::filesystem::path& dir);

// Loads an OTB sequence folder: img/ with numbered images (any digit count),
// groundtruth_rect.txt, optional otb_meta.json (startFrame, endFrame, gt_skip,
// attributes) or attrs.txt. `groundtruth_name` picks the annotation file
// (OTB keeps two targets of one video as groundtruth_rect.1.txt / .2.txt).
// Requires: every frame in the range present, ground truth at least as long
// as the frames. Throws ilnet::Error naming the file otherwise.
Sequence load_otb_sequence(const std::filesystem::path& dir, const std::string& groundtruth_name = "groundtruth_rect.txt",
                           const std::string& name = "");

// A folder of images, ordered by the number in their names (else by name).
Sequence load_image_folder(const std::filesystem::path& dir);

// A video file (checked to open).
Sequence load_video(const std::filesystem::path& file);

// Any of the above, chosen by what `path` is.
Sequence load_input(const std::filesystem::path& path);

// The layout of the dataset folder `dir`, from what it holds:
// - otb: <Seq>/img/0001.jpg + <Seq>/groundtruth_rect.txt (or `dir` is one);
// - uav123: data_seq/UAV123/<seq>/000001.jpg + anno/UAV123/<seq>.txt;
// - trackingnet: frames/<seq>/0.jpg + anno/<seq>.txt (a split folder, TEST or TRAIN_k);
// - got10k: <seq>/00000001.jpg + groundtruth.txt + absence.label or cover.label (a split folder);
// - lasot: <class>/<class>-<n>/img/00000001.jpg + groundtruth.txt + full_occlusion.txt;
// - vot: <seq>/color/00000001.jpg (or <seq>/00000001.jpg) + groundtruth.txt.
// Throws ilnet::Error naming `dir` when it matches none.
DatasetFormat detect_dataset_format(const std::filesystem::path& dir);

// Every sequence of the dataset folder `dir` in `format` (kAuto: detected),
// sorted by name; `only`, when not empty, keeps those names (each must exist).
// - otb: one level of sequence folders (or `dir` itself); a folder with
//   groundtruth_rect.1.txt and .2.txt gives NAME-1 and NAME-2; links to
//   folders count, and so do links stored as small files holding the
//   target's path (as git checks links out without symlink support).
// - uav123: <seq> from anno/UAV123/<seq>.txt, its frames in
//   data_seq/UAV123/<seq>/, or, for the parts of one video (bird1_1,
//   bird1_2, ...), the range configSeqs.m (the UAV123 toolkit's list, in
//   `dir` or beside anno/) gives; NaN lines mark the target absent;
//   anno/UAV123/att/<seq>.txt gives the attributes.
// - lasot: <class>-<n>, absent where full_occlusion.txt or out_of_view.txt
//   says 1; a testing_set.txt in `dir` (LaSOT's test split list) keeps the
//   sequences it names, each of which must be present.
// - got10k: the sequences list.txt names (else every sequence folder),
//   absent where absence.label is 1 or cover.label is 0; a groundtruth.txt of
//   one line (the test split) gives an unscored sequence.
// - trackingnet: each anno/<seq>.txt with frames/<seq>/; one line: unscored.
// - vot: the sequences list.txt names (else every sequence folder); polygons
//   become their axis-aligned bounding boxes (one-pass evaluation).
// Requires of every format: frames numbered without a gap, and ground truth
// (and labels) of one line a frame. Throws ilnet::Error naming the file
// otherwise, and when the dataset holds no sequence.
std::vector<Sequence> load_dataset(const std::filesystem::path& dir, const std::vector<std::string>& only = {},
                                   DatasetFormat format = DatasetFormat::kAuto);

// Annotations of a dataset for scoring. Accepts any dataset load_dataset
// reads, or the OTB toolkit layout `groundtruth/<Seq>/groundtruth_rect.txt`
// with a `*meta*.json` beside it (startFrame, endFrame, gt_skip, attributes).
std::vector<Annotation> load_annotations(const std::filesystem::path& dir, const std::vector<std::string>& only = {},
                                         DatasetFormat format = DatasetFormat::kAuto);

// ---- frames ---------------------------------------------------------------

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Reads the next frame (8-bit BGR). Returns false at the end. Throws
  // ilnet::Error naming the file when a frame cannot be read or decoded.
  virtual bool next(cv::Mat& frame) = 0;
  // Number of frames when known in advance.
  virtual std::optional<std::size_t> size() const = 0;
  // Frames per second of the source when it has one (videos, cameras).
  virtual double fps() const { return 0; }
  // A one-line warning about the frame next() returned last (e.g. a JPEG cut
  // short and decoded only in part); empty when it was read cleanly.
  virtual std::string frame_warning() const { return {}; }
};

std::unique_ptr<FrameSource> open_frames(const Sequence& sequence);

// A camera by index (cv::VideoCapture). Throws ilnet::Error if it cannot open.
std::unique_ptr<FrameSource> open_camera(int index);

}  // namespace ilnet
