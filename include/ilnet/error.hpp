#pragma once
// Error reporting shared by the library and the CLI.
//
// Every failure caused by bad input (a file, a command-line value) is thrown as
// ilnet::Error whose message is one line that names the offending file (and
// line, where there is one) and says what is wrong. The CLI prints it as is and
// exits non-zero.
#include <filesystem>
#include <stdexcept>
#include <string>

namespace ilnet {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// "path: message"
[[noreturn]] void fail(const std::filesystem::path& file, const std::string& message);
// "path:line: message" (line is 1-based)
[[noreturn]] void fail(const std::filesystem::path& file, std::size_t line, const std::string& message);

}  // namespace ilnet
