// Frame files: listing, numbering and natural order.
#include "frame_files.hpp"

#include <algorithm>
#include <cctype>
#include <iterator>

#include "ilnet/error.hpp"
#include "sequence_meta.hpp"

namespace fs = std::filesystem;

namespace ilnet {

bool is_image_file(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  static const char* const kExts[] = {".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp", ".ppm", ".pgm"};
  return std::any_of(std::begin(kExts), std::end(kExts), [&](const char* e) { return ext == e; });
}

std::vector<fs::directory_entry> list_folder(const fs::path& dir) {
  std::vector<fs::directory_entry> entries;
  std::error_code ec;
  fs::directory_iterator it(dir, ec), end;
  for (; !ec && it != end; it.increment(ec)) entries.push_back(*it);
  if (ec) fail(dir, "cannot list folder: " + ec.message());
  return entries;
}

bool is_folder(const fs::directory_entry& entry) {
  std::error_code ec;
  return entry.is_directory(ec);
}

bool is_file(const fs::directory_entry& entry) {
  std::error_code ec;
  return entry.is_regular_file(ec);
}

std::vector<fs::path> list_images(const fs::path& dir) {
  std::vector<fs::path> images;
  for (const auto& entry : list_folder(dir))
    if (is_file(entry) && is_image_file(entry.path())) images.push_back(entry.path());
  return images;
}

bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit((unsigned char)a[i]) && std::isdigit((unsigned char)b[j])) {
      std::size_t i2 = i, j2 = j;
      while (i2 < a.size() && std::isdigit((unsigned char)a[i2])) ++i2;
      while (j2 < b.size() && std::isdigit((unsigned char)b[j2])) ++j2;
      std::string na = a.substr(i, i2 - i), nb = b.substr(j, j2 - j);
      na.erase(0, std::min(na.find_first_not_of('0'), na.size()));
      nb.erase(0, std::min(nb.find_first_not_of('0'), nb.size()));
      if (na.size() != nb.size()) return na.size() < nb.size();
      if (na != nb) return na < nb;
      i = i2, j = j2;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i, ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

std::map<long, fs::path> numbered_images(const fs::path& dir, const std::string& layout) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) fail(dir, "no such folder (" + layout + ")");
  std::map<long, fs::path> numbered;
  for (const auto& p : list_images(dir)) {
    const std::string stem = p.stem().string();
    if (stem.empty() || !std::all_of(stem.begin(), stem.end(), [](unsigned char c) { return std::isdigit(c); }))
      fail(p, "frame name is not a number (" + layout + ")");
    const std::size_t lead = stem.find_first_not_of('0');
    const long number = lead == std::string::npos ? 0 : stem.size() - lead > 9 ? kMaxFrameNumber + 1 : std::stol(stem);
    if (number > kMaxFrameNumber) fail(p, "frame number is larger than " + std::to_string(kMaxFrameNumber));
    if (numbered.count(number)) fail(p, "frame number " + std::to_string(number) + " appears twice");
    numbered[number] = p;
  }
  if (numbered.empty()) fail(dir, "contains no images");
  return numbered;
}

std::vector<fs::path> frame_range(const std::map<long, fs::path>& numbered, const fs::path& dir, long first, long last) {
  std::vector<fs::path> frames;
  const fs::path sample = numbered.begin()->second;
  for (long n = first; n <= last; ++n) {
    const auto it = numbered.find(n);
    if (it == numbered.end()) {
      std::string digits = std::to_string(n);
      const std::size_t width = sample.stem().string().size();
      if (digits.size() < width) digits.insert(0, width - digits.size(), '0');
      fail(dir / (digits + sample.extension().string()),
           "missing frame " + std::to_string(n) + " (sequence runs from " + std::to_string(first) + " to " +
               std::to_string(last) + ")");
    }
    frames.push_back(it->second);
  }
  return frames;
}

std::vector<fs::path> contiguous_frames(const fs::path& dir, const std::string& layout) {
  const auto numbered = numbered_images(dir, layout);
  return frame_range(numbered, dir, numbered.begin()->first, numbered.rbegin()->first);
}

}  // namespace ilnet
