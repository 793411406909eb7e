#pragma once
// Inputs: box text files, OTB sequences, image folders, videos and cameras.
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
};

// Sequence annotations without images: what scoring needs.
struct Annotation {
  std::string name;
  std::vector<Box> groundtruth;  // already cut to the scored frames
  std::filesystem::path groundtruth_file;
  std::vector<std::string> attributes;
};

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

// Every OTB sequence below `dir` (one level), sorted by name. A folder with
// groundtruth_rect.1.txt and .2.txt gives NAME-1 and NAME-2. Links to folders
// count, and so do links stored as small files holding the target's path (as
// git checks links out without symlink support). `only`, when not
// empty, keeps those names (each must exist). Throws ilnet::Error if none.
std::vector<Sequence> load_dataset(const std::filesystem::path& dir, const std::vector<std::string>& only = {});

// Annotations of a dataset for scoring. Accepts a folder of OTB sequence
// folders, or the toolkit layout `groundtruth/<Seq>/groundtruth_rect.txt` with
// a `*meta*.json` beside it (startFrame, endFrame, gt_skip, attributes).
std::vector<Annotation> load_annotations(const std::filesystem::path& dir, const std::vector<std::string>& only = {});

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
