#pragma once
// Frame files of a sequence folder (internal): image names, their numbers and
// natural order, shared by the dataset readers.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace ilnet {

bool is_image_file(const std::filesystem::path& p);

// The entries directly in `dir`. Throws ilnet::Error naming the folder when
// it cannot be listed.
std::vector<std::filesystem::directory_entry> list_folder(const std::filesystem::path& dir);
// Whether an entry is a folder / a regular file, links followed: false for a
// dangling link or one that cannot be examined (not an error: such an entry
// is simply no sequence or frame).
bool is_folder(const std::filesystem::directory_entry& entry);
bool is_file(const std::filesystem::directory_entry& entry);

// The image files directly in `dir` (unordered). Throws ilnet::Error naming
// the folder when it cannot be listed.
std::vector<std::filesystem::path> list_images(const std::filesystem::path& dir);

// Compares names with digit runs taken as numbers ("img2" < "img10").
bool natural_less(const std::string& a, const std::string& b);

// The images of `dir` by the number their name is: every image's stem must
// be all digits (`layout` says how the dataset names them, for the message),
// no number twice. Throws ilnet::Error naming the file otherwise, or the
// folder when it holds no image.
std::map<long, std::filesystem::path> numbered_images(const std::filesystem::path& dir, const std::string& layout);

// Frames first..last of `numbered`, each present. Throws ilnet::Error naming
// the first missing frame's file (in the folder's digit width).
std::vector<std::filesystem::path> frame_range(const std::map<long, std::filesystem::path>& numbered,
                                               const std::filesystem::path& dir, long first, long last);

// Every numbered image of `dir`, in order, with no gap.
std::vector<std::filesystem::path> contiguous_frames(const std::filesystem::path& dir, const std::string& layout);

}  // namespace ilnet
