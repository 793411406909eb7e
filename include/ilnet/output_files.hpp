#pragma once
// Output files: written so that a reader never sees half a file, every write
// error is reported, and nothing the user did not name as an output is
// replaced (device nodes, symlinks, inputs).
#include <filesystem>
#include <string>
#include <vector>

namespace ilnet {

// The name that means standard output wherever a file is written.
inline constexpr const char* kStdoutName = "-";

// Creates the file's folder if needed. Throws ilnet::Error naming it.
void ensure_parent_folder(const std::filesystem::path& file);

// Writes `text` to `file`. A regular file (or a new one) is replaced
// atomically: the text goes to a temporary file in the same folder, which is
// renamed over it (and removed on failure); the file's mode is kept, and a
// file this process may not write, or one another process is streaming
// (LineWriter's lock), is refused. A symlink is followed: its target is
// replaced and the link kept. Anything else (a device, a FIFO) is written in
// place, and "-", /dev/stdout, /dev/stderr and /dev/fd/N go to this process's
// descriptor. Throws ilnet::Error naming the file on any failure, ENOSPC
// included.
void write_text_file(const std::filesystem::path& file, const std::string& text);

// True for the names of standard output ("-", /dev/stdout, /dev/fd/1).
bool is_standard_output(const std::filesystem::path& file);

// A file written line by line, each line on disk when write_line returns: the
// boxes of a run, so that a run stopped at any frame keeps what it tracked.
// A regular file is locked (advisory, flock) for the writer's lifetime, so a
// second process writing the same file is refused instead of garbling it,
// and is emptied only when the first line is written (a run that fails
// before its first box leaves the earlier file as it was).
class LineWriter {
 public:
  LineWriter() = default;
  // Opens `file` ("-": standard output), creating its folder. Throws
  // ilnet::Error naming the file if it cannot be written or is locked.
  explicit LineWriter(const std::filesystem::path& file);
  ~LineWriter();
  LineWriter(LineWriter&& other) noexcept;
  LineWriter& operator=(LineWriter&& other) noexcept;
  LineWriter(const LineWriter&) = delete;
  LineWriter& operator=(const LineWriter&) = delete;

  bool is_open() const { return fd_ >= 0; }
  // Writes `line` and a newline. Throws ilnet::Error naming the file.
  void write_line(const std::string& line);

 private:
  void close();
  std::filesystem::path file_;
  int fd_ = -1;
  bool owns_fd_ = false;
  bool truncate_pending_ = true;
};

// A path given on the command line, with the option that named it.
struct NamedPath {
  std::string option;          // e.g. "--stats"
  std::filesystem::path path;  // empty: not given (ignored)
  bool folder = false;         // an output folder (eval --out, --plots) rather than a file
};

// Checks, before any work, that no output is or lies inside an input (hard
// links included), that no input lies inside an output folder, that no two
// outputs are the same file or lie inside one another, and that no file
// output is an existing folder; then creates the outputs' folders and makes
// sure a file can be created in each. Standard output and existing device
// nodes are exempt. Throws ilnet::Error naming the option and the path.
void check_output_paths(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs);

}  // namespace ilnet
