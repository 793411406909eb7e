#pragma once
// Shared by the fuzz targets: a scratch folder of this process's own, writing
// the input into files there, and the parsers' error contract.
#include <unistd.h>

#include <cstdint>
#include <stdexcept>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "ilnet/error.hpp"

namespace ilnet::fuzz {

namespace fs = std::filesystem;

class ScratchDir {
 public:
  ScratchDir() : path_(fs::temp_directory_path() / ("ilnet_fuzz_" + std::to_string(::getpid()))) {
    fs::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

inline const fs::path& scratch() {
  static const ScratchDir dir;
  return dir.path();
}

// A broken contract: libFuzzer reports the abort with the input; the corpus
// replay in the normal test suite (ILNET_FUZZ_REPLAY) gets an exception.
[[noreturn]] inline void violation(const std::string& what) {
#ifdef ILNET_FUZZ_REPLAY
  throw std::logic_error(what);
#else
  std::fprintf(stderr, "fuzz harness: %s\n", what.c_str());
  std::abort();
#endif
}

inline void write_bytes(const fs::path& file, std::string_view bytes) {
  fs::create_directories(file.parent_path());
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  if (!out) violation("cannot write " + file.string());
}

inline std::string_view as_text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// Splits the input at the first `separator`: (before, after); after is empty
// when there is no separator.
inline std::pair<std::string_view, std::string_view> split_at(std::string_view all, std::string_view separator) {
  const auto at = all.find(separator);
  if (at == std::string_view::npos) return {all, {}};
  return {all.substr(0, at), all.substr(at + separator.size())};
}

// Bad input must give an ilnet::Error of one line that names the offending
// file (any file under `folder`, or `folder` itself). Anything else (another
// exception type escapes to libFuzzer and is reported as a crash) is a bug.
inline void check_error(const Error& e, const fs::path& folder) {
  const std::string msg = e.what();
  if (std::getenv("ILNET_FUZZ_VERBOSE")) std::fprintf(stderr, "ilnet::Error: %s\n", msg.c_str());
  if (msg.find('\n') != std::string::npos || msg.find(folder.string()) == std::string::npos)
    violation("error message does not name the file or is not one line: " + msg);
}

}  // namespace ilnet::fuzz

// The entry point: libFuzzer's, or under ILNET_FUZZ_REPLAY a function of the
// normal test suite, ilnet::fuzz::replay_NAME, that runs one input.
#ifdef ILNET_FUZZ_REPLAY
#define ILNET_FUZZ_TARGET(name)                                      \
  namespace ilnet::fuzz {                                            \
  int replay_##name(const std::uint8_t* data, std::size_t size);     \
  }                                                                  \
  int ilnet::fuzz::replay_##name(const std::uint8_t* data, std::size_t size)
#else
#define ILNET_FUZZ_TARGET(name) extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
#endif
