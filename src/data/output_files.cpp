#include <fstream>

#include "ilnet/data.hpp"
#include "ilnet/error.hpp"

namespace ilnet {

void ensure_parent_folder(const fs::path& file) {
  if (!file.has_parent_path()) return;
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  if (ec) fail(file.parent_path(), "cannot create folder: " + ec.message());
}

void write_text_file(const fs::path& file, const std::string& text) {
  ensure_parent_folder(file);
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) fail(file, "cannot be written");
    out << text;
    if (!out.flush()) fail(file, "write failed");
  }
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) fail(file, "cannot be written: " + ec.message());
}

}  // namespace ilnet
