// Output files: atomic replacement for regular files, writes through devices
// and symlinks, every error reported, advisory locks against a second writer.
#include "ilnet/output_files.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <fstream>
#include <optional>

#include "ilnet/error.hpp"

namespace ilnet {

namespace fs = std::filesystem;

namespace {

std::string errno_text(int err) { return std::strerror(err); }

// /dev/stdout, /dev/fd/N and the like name a descriptor this process already
// has: reopening them would start a pipe's reader over or write at offset 0
// of a file opened for appending, so they are written through that descriptor.
std::optional<int> descriptor_alias(const fs::path& file) {
  const std::string s = file.string();
  if (s == kStdoutName || s == "/dev/stdout") return STDOUT_FILENO;
  if (s == "/dev/stderr") return STDERR_FILENO;
  for (const char* prefix : {"/dev/fd/", "/proc/self/fd/"}) {
    const std::string p = prefix;
    if (s.size() > p.size() && s.compare(0, p.size(), p) == 0 &&
        s.find_first_not_of("0123456789", p.size()) == std::string::npos)
      return std::stoi(s.substr(p.size(), 9));
  }
  return std::nullopt;
}

std::string shown_name(const fs::path& file) {
  return descriptor_alias(file) == STDOUT_FILENO ? std::string("standard output") : file.string();
}

// Writes all of `data` to `fd`; false with errno set on failure.
bool write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += n;
    size -= std::size_t(n);
  }
  return true;
}

// The process's umask, read without changing it (umask(2) would race with
// other threads creating files).
mode_t current_umask() {
  static const mode_t mask = [] {
    std::ifstream status("/proc/self/status");
    std::string key;
    while (status >> key) {
      if (key == "Umask:") {
        std::string value;
        status >> value;
        return mode_t(std::stoul(value, nullptr, 8));
      }
      status.ignore(1 << 20, '\n');
    }
    return mode_t(022);
  }();
  return mask;
}

// Where writing `file` really goes: symlinks (also dangling ones) followed.
fs::path follow_links(const fs::path& file) {
  fs::path current = file;
  for (int hops = 0; hops < 40; ++hops) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(current, ec))) return current;
    fs::path target = fs::read_symlink(current, ec);
    if (ec) fail(file, "cannot follow symlink: " + ec.message());
    current = target.is_absolute() ? target : current.parent_path() / target;
  }
  fail(file, "too many levels of symlinks");
}

void write_to_descriptor(const fs::path& shown, int fd, const std::string& text) {
  if (fd == STDOUT_FILENO) std::fflush(stdout);
  if (!write_all(fd, text.data(), text.size())) fail(shown_name(shown), "write failed: " + errno_text(errno));
}

void write_in_place(const fs::path& shown, const fs::path& file, const std::string& text, bool truncate) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_CLOEXEC | (truncate ? O_TRUNC : 0));
  if (fd < 0) fail(shown, "cannot be written: " + errno_text(errno));
  const bool ok = write_all(fd, text.data(), text.size());
  const int err = errno;
  if (::close(fd) != 0 && ok) fail(shown, "write failed: " + errno_text(errno));
  if (!ok) fail(shown, "write failed: " + errno_text(err));
}

// A regular file another process is streaming (LineWriter holds its lock) is
// not replaced under it.
void refuse_if_locked(const fs::path& shown, const fs::path& file) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  const bool locked = ::flock(fd, LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);
  if (locked) fail(shown, "is being written by another process; refusing to replace it");
}

void replace_atomically(const fs::path& shown, const fs::path& file, const std::string& text) {
  struct stat existing {};
  const bool exists = ::stat(file.c_str(), &existing) == 0;
  if (exists) {
    // Renaming over a file needs only the folder's permission; writing it must also be allowed.
    if (::access(file.c_str(), W_OK) != 0) fail(shown, "cannot be written: " + errno_text(errno));
    refuse_if_locked(shown, file);
  }
  const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  // A short fixed name: "<name>.tmp" fails for names near NAME_MAX.
  std::string tmp = (dir / ".ilnet-XXXXXX.tmp").string();
  const int fd = ::mkstemps(tmp.data(), 4);
  if (fd < 0) {
    // A writable file in a folder that is not: written in place, without the atomic rename.
    if (exists && errno == EACCES) return write_in_place(shown, file, text, true);
    fail(shown, "cannot be written: " + errno_text(errno));
  }
  auto give_up = [&](const std::string& what, int err) {
    ::close(fd);
    ::unlink(tmp.c_str());
    fail(shown, what + ": " + errno_text(err));
  };
  const mode_t mode = exists ? (existing.st_mode & 07777) : (0666 & ~current_umask());
  if (::fchmod(fd, mode) != 0) give_up("cannot be written", errno);
  if (!write_all(fd, text.data(), text.size())) give_up("write failed", errno);
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(shown, "write failed: " + errno_text(err));
  }
  if (::rename(tmp.c_str(), file.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail(shown, "cannot be written: " + errno_text(err));
  }
}

// Absolute, with symlinks of its existing part resolved: two names of one
// file compare equal.
fs::path identity(const fs::path& p) {
  std::error_code ec;
  fs::path abs = fs::absolute(p, ec);
  if (ec) return p.lexically_normal();
  fs::path canon = fs::weakly_canonical(follow_links(abs), ec);
  return ec ? abs.lexically_normal() : canon;
}

bool lies_within(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // a trailing separator
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

// A path whose writes go to a device or descriptor, not a file (/dev/null, /dev/stdout).
bool is_device(const fs::path& p) {
  if (descriptor_alias(p)) return true;
  std::error_code ec;
  const auto st = fs::status(p, ec);
  return !ec && fs::exists(st) && !fs::is_regular_file(st) && !fs::is_directory(st);
}

struct FileId {
  dev_t dev;
  ino_t ino;
  bool operator==(const FileId& o) const { return dev == o.dev && ino == o.ino; }
};

std::optional<FileId> file_id(const fs::path& p) {
  struct stat st {};
  if (::stat(p.c_str(), &st) != 0) return std::nullopt;
  return FileId{st.st_dev, st.st_ino};
}

// True when the existing regular file `out` is a hard link of `input` or of
// a file below it (a second name no path comparison can see).
bool is_hard_link_of_input(const fs::path& out, const fs::path& input) {
  struct stat st {};
  if (::stat(out.c_str(), &st) != 0 || !S_ISREG(st.st_mode) || st.st_nlink < 2) return false;
  const FileId id{st.st_dev, st.st_ino};
  std::error_code ec;
  if (!fs::is_directory(input, ec)) return file_id(input) == id;
  for (auto it = fs::recursive_directory_iterator(input, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec))
    if (it->is_regular_file(ec) && file_id(it->path()) == id) return true;
  return false;
}

// Creates the output's folder and makes sure a file can be created there and
// the name is legal, so that a bad path fails before minutes of tracking.
void probe_writable(const NamedPath& out) {
  const fs::path target = follow_links(out.path);
  if (out.folder) {
    std::error_code ec;
    fs::create_directories(target, ec);
    if (ec) fail(out.path, out.option + " folder cannot be created: " + ec.message());
    return;
  }
  if (!target.has_filename()) fail(out.path, "names a folder; " + out.option + " needs a file name");
  if (target.filename().string().size() > NAME_MAX) fail(out.path, "file name longer than " + std::to_string(NAME_MAX) + " bytes");
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) fail(out.path, "cannot be created: " + dir.string() + " is not a folder");
  fs::create_directories(dir, ec);
  if (ec) fail(out.path, "its folder cannot be created: " + ec.message());
  std::string tmp = (dir / ".ilnet-XXXXXX.tmp").string();
  const int fd = ::mkstemps(tmp.data(), 4);
  if (fd >= 0) {
    ::close(fd);
    ::unlink(tmp.c_str());
  } else if (::access(target.c_str(), W_OK) != 0) {
    fail(out.path, "cannot be written: " + errno_text(errno));
  }
}

}  // namespace

void ensure_parent_folder(const fs::path& file) {
  if (!file.has_parent_path() || descriptor_alias(file)) return;
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  if (ec) fail(file, "its folder " + file.parent_path().string() + " cannot be created: " + ec.message());
}

void write_text_file(const fs::path& file, const std::string& text) {
  if (const auto fd = descriptor_alias(file)) return write_to_descriptor(file, *fd, text);
  ensure_parent_folder(file);
  const fs::path target = follow_links(file);
  struct stat st {};
  if (::stat(target.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) fail(file, "is a folder, not a file");
    if (!S_ISREG(st.st_mode)) return write_in_place(file, target, text, false);
  }
  replace_atomically(file, target, text);
}

bool is_standard_output(const fs::path& file) { return descriptor_alias(file) == STDOUT_FILENO; }

LineWriter::LineWriter(const fs::path& file) : file_(file) {
  if (const auto fd = descriptor_alias(file)) {
    fd_ = *fd;
    truncate_pending_ = false;
    return;
  }
  ensure_parent_folder(file);
  fd_ = ::open(file.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0666);
  if (fd_ < 0) fail(file, "cannot be written: " + errno_text(errno));
  owns_fd_ = true;
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {  // a device or FIFO: write through
    truncate_pending_ = false;
    return;
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    close();
    if (err == EWOULDBLOCK) fail(file, "is being written by another process; refusing to write it too");
    fail(file, "cannot be locked: " + errno_text(err));
  }
}

LineWriter::~LineWriter() { close(); }

LineWriter::LineWriter(LineWriter&& other) noexcept
    : file_(std::move(other.file_)), fd_(other.fd_), owns_fd_(other.owns_fd_), truncate_pending_(other.truncate_pending_) {
  other.fd_ = -1;
  other.owns_fd_ = false;
}

LineWriter& LineWriter::operator=(LineWriter&& other) noexcept {
  if (this != &other) {
    close();
    file_ = std::move(other.file_);
    fd_ = other.fd_;
    owns_fd_ = other.owns_fd_;
    truncate_pending_ = other.truncate_pending_;
    other.fd_ = -1;
    other.owns_fd_ = false;
  }
  return *this;
}

void LineWriter::close() {
  if (owns_fd_ && fd_ >= 0) ::close(fd_);
  fd_ = -1;
  owns_fd_ = false;
}

void LineWriter::write_line(const std::string& line) {
  if (fd_ < 0) fail(file_, "is not open for writing");
  // Truncated only when the first line is ready: a run refused before its
  // first box (a bad initial box) leaves the earlier results in place.
  if (truncate_pending_) {
    if (::ftruncate(fd_, 0) != 0) fail(file_, "cannot be written: " + errno_text(errno));
    truncate_pending_ = false;
  }
  const std::string text = line + "\n";
  if (!write_all(fd_, text.data(), text.size())) fail(shown_name(file_), "write failed: " + errno_text(errno));
}

void check_output_paths(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs) {
  std::vector<std::pair<const NamedPath*, fs::path>> seen;
  for (const auto& out : outputs) {
    if (out.path.empty() || is_device(out.path)) continue;
    std::error_code ec;
    if (!out.folder && fs::is_directory(out.path, ec))
      fail(out.path, "is a folder; " + out.option + " needs a file name");
    if (out.folder && fs::exists(out.path, ec) && !fs::is_directory(out.path, ec))
      fail(out.path, "is a file; " + out.option + " needs a folder");
    const fs::path id = identity(out.path);
    for (const auto& in : inputs) {
      if (in.path.empty() || is_device(in.path)) continue;
      const fs::path input = identity(in.path);
      if (id == input || is_hard_link_of_input(out.path, in.path))
        fail(out.path, out.option + " would overwrite an input (" + in.option + ")");
      if (lies_within(id, input))
        fail(out.path, out.option + " lies inside an input (" + in.option + " " + in.path.string() + ")");
      if (out.folder && lies_within(input, id))
        fail(in.path, "the input given as " + in.option + " lies inside the output folder " + out.option + " " +
                          out.path.string());
    }
    for (const auto& [other, other_id] : seen) {
      if (id == other_id || (file_id(out.path) && file_id(out.path) == file_id(other->path)))
        fail(out.path, "given as both " + other->option + " and " + out.option);
      if (other->folder != out.folder && (lies_within(id, other_id) || lies_within(other_id, id)))
        fail(out.path, out.option + " and " + other->option + " overlap: one lies inside the other");
    }
    seen.push_back({&out, id});
  }
  for (const auto& out : outputs)
    if (!out.path.empty() && !is_device(out.path)) probe_writable(out);
}

}  // namespace ilnet
