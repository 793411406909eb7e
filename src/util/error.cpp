#include "ilnet/error.hpp"

namespace ilnet {

void fail(const std::filesystem::path& file, const std::string& message) {
  throw Error(file.string() + ": " + message);
}

void fail(const std::filesystem::path& file, std::size_t line, const std::string& message) {
  throw Error(file.string() + ":" + std::to_string(line) + ": " + message);
}

}  // namespace ilnet
