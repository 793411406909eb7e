#pragma once
// The dataset layouts' readers (internal): each lists its sequences by name
// without reading them, so that a run over a few sequences of a large
// dataset reads only those.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "ilnet/data.hpp"

namespace ilnet::formats {

struct DatasetEntry {
  std::string name;
  std::function<Sequence()> load;
};

// True when `dir` is laid out as the format says (data.hpp,
// detect_dataset_format); cheap: a few stats, no file read.
bool is_otb(const std::filesystem::path& dir);
bool is_uav123(const std::filesystem::path& dir);
bool is_trackingnet(const std::filesystem::path& dir);
bool is_got10k(const std::filesystem::path& dir);
bool is_lasot(const std::filesystem::path& dir);
bool is_vot(const std::filesystem::path& dir);

// The sequences of each layout. Throws ilnet::Error naming the file when a
// list or the layout itself is malformed.
std::vector<DatasetEntry> otb_entries(const std::filesystem::path& dir);
std::vector<DatasetEntry> uav123_entries(const std::filesystem::path& dir);
std::vector<DatasetEntry> trackingnet_entries(const std::filesystem::path& dir);
std::vector<DatasetEntry> got10k_entries(const std::filesystem::path& dir);
std::vector<DatasetEntry> lasot_entries(const std::filesystem::path& dir);
std::vector<DatasetEntry> vot_entries(const std::filesystem::path& dir);

// ---- helpers shared by the readers ----

// Keeps the names of `only` (when not empty), in its order. Throws
// ilnet::Error naming `dir` for a name it lacks.
void keep_only(std::vector<std::string>& names, const std::vector<std::string>& only, const std::filesystem::path& dir);

// The folders directly in `dir` (links to folders included), sorted.
std::vector<std::filesystem::path> subfolders(const std::filesystem::path& dir);

// A folder of sequence folders (GOT-10k, VOT): those its list.txt names,
// each of which must hold groundtruth.txt, else every subfolder `is_sequence`
// accepts; `load` reads one. Throws ilnet::Error naming list.txt.
std::vector<DatasetEntry> listed_sequences(const std::filesystem::path& dir,
                                           bool (*is_sequence)(const std::filesystem::path&),
                                           Sequence (*load)(const std::filesystem::path&));

// Whether some folder directly in `dir` is a sequence by `is_sequence`.
bool any_subfolder(const std::filesystem::path& dir, bool (*is_sequence)(const std::filesystem::path&));

// Names, one a line (blank lines and surrounding spaces ignored; each a
// plain file name). Throws ilnet::Error "file:line: ..." on a name with a
// '/', a control character, "." or "..", and on one named twice.
std::vector<std::string> read_name_list(const std::filesystem::path& file);

// Integer labels 0..max_value separated by commas, spaces or line breaks
// (LaSOT writes them on one line, GOT-10k one a line); exactly `frames` of
// them. Throws ilnet::Error naming the file and the label otherwise.
std::vector<int> read_labels(const std::filesystem::path& file, std::size_t frames, int max_value);

// Fills seq.groundtruth from `file` for seq.frames: one box a frame, or, when
// `first_only_allowed`, one box for the first frame (seq.scored false, NaN
// boxes after it). Frames whose box is NaN are marked absent. Throws
// ilnet::Error naming the file when the counts differ.
void read_sequence_groundtruth(Sequence& seq, const std::filesystem::path& file, bool first_only_allowed);

// Marks the frames where `flags` is non-zero absent (seq.absent grows to
// one flag a frame).
void mark_absent(Sequence& seq, const std::vector<int>& flags, bool absent_when_zero = false);

}  // namespace ilnet::formats
