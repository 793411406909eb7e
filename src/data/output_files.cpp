// Output files: atomic replacement for regular files, writes through devices
// and symlinks, every error reported, advisory locks for streamed box files.
#include "ilnet/output_files.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "ilnet/error.hpp"

namespace ilnet {

namespace fs = std::filesystem;

namespace {

std::string errno_text(int err) { return std::strerror(err); }

bool is_stdout(const fs::path& file) { return file == kStdoutName; }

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

void write_in_place(const fs::path& file, const std::string& text) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) fail(file, "cannot be written: " + errno_text(errno));
  const bool ok = write_all(fd, text.data(), text.size());
  const int err = errno;
  if (::close(fd) != 0 && ok) fail(file, "write failed: " + errno_text(errno));
  if (!ok) fail(file, "write failed: " + errno_text(err));
}

void replace_atomically(const fs::path& shown, const fs::path& file, const std::string& text) {
  struct stat existing {};
  const bool exists = ::stat(file.c_str(), &existing) == 0;
  const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  // A short fixed name: "<name>.tmp" fails for names near NAME_MAX.
  std::string tmp = (dir / ".ilnet-XXXXXX.tmp").string();
  const int fd = ::mkstemps(tmp.data(), 4);
  if (fd < 0) fail(shown, "cannot be written: " + errno_text(errno));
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

// A path whose writes go to a device, not a file (e.g. /dev/null, /dev/stdout).
bool is_device(const fs::path& p) {
  std::error_code ec;
  const auto st = fs::status(p, ec);
  return !ec && fs::exists(st) && !fs::is_regular_file(st) && !fs::is_directory(st);
}

}  // namespace

void ensure_parent_folder(const fs::path& file) {
  if (!file.has_parent_path() || is_stdout(file)) return;
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  if (ec) fail(file.parent_path(), "cannot create folder: " + ec.message());
}

void write_text_file(const fs::path& file, const std::string& text) {
  if (is_stdout(file)) {
    std::fflush(stdout);
    if (!write_all(STDOUT_FILENO, text.data(), text.size())) fail("standard output", "write failed: " + errno_text(errno));
    return;
  }
  ensure_parent_folder(file);
  const fs::path target = follow_links(file);
  struct stat st {};
  if (::stat(target.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) fail(file, "is a folder, not a file");
    if (!S_ISREG(st.st_mode)) return write_in_place(file, text);
  }
  replace_atomically(file, target, text);
}

LineWriter::LineWriter(const fs::path& file) : file_(file) {
  if (is_stdout(file)) {
    fd_ = STDOUT_FILENO;
    return;
  }
  ensure_parent_folder(file);
  fd_ = ::open(file.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0666);
  if (fd_ < 0) fail(file, "cannot be written: " + errno_text(errno));
  owns_fd_ = true;
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) return;  // a device or FIFO: write through
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    close();
    if (err == EWOULDBLOCK) fail(file, "is being written by another process; refusing to write it too");
    fail(file, "cannot be locked: " + errno_text(err));
  }
  // Truncated only once locked, so a refused second writer leaves the first one's lines.
  if (::ftruncate(fd_, 0) != 0) {
    const int err = errno;
    close();
    fail(file, "cannot be written: " + errno_text(err));
  }
}

LineWriter::~LineWriter() { close(); }

LineWriter::LineWriter(LineWriter&& other) noexcept
    : file_(std::move(other.file_)), fd_(other.fd_), owns_fd_(other.owns_fd_) {
  other.fd_ = -1;
  other.owns_fd_ = false;
}

LineWriter& LineWriter::operator=(LineWriter&& other) noexcept {
  if (this != &other) {
    close();
    file_ = std::move(other.file_);
    fd_ = other.fd_;
    owns_fd_ = other.owns_fd_;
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
  const std::string text = line + "\n";
  if (!write_all(fd_, text.data(), text.size()))
    fail(is_stdout(file_) ? fs::path("standard output") : file_, "write failed: " + errno_text(errno));
}

void check_output_paths(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs) {
  std::vector<std::pair<const NamedPath*, fs::path>> seen;
  for (const auto& out : outputs) {
    if (out.path.empty() || is_stdout(out.path) || is_device(out.path)) continue;
    std::error_code ec;
    if (!out.folder && fs::is_directory(out.path, ec))
      fail(out.path, "is a folder; " + out.option + " needs a file name");
    if (out.folder && fs::exists(out.path, ec) && !fs::is_directory(out.path, ec))
      fail(out.path, "is a file; " + out.option + " needs a folder");
    const fs::path id = identity(out.path);
    for (const auto& in : inputs) {
      if (in.path.empty() || is_device(in.path)) continue;
      const fs::path input = identity(in.path);
      if (id == input) fail(out.path, out.option + " would overwrite an input (" + in.option + ")");
      if (lies_within(id, input))
        fail(out.path, out.option + " lies inside an input (" + in.option + " " + in.path.string() + ")");
    }
    for (const auto& [other, other_id] : seen) {
      if (id == other_id) fail(out.path, "given as both " + other->option + " and " + out.option);
    }
    seen.push_back({&out, id});
  }
}

}  // namespace ilnet
