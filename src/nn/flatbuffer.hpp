#pragma once
// A minimal, bounds-checked flatbuffer reader: enough to walk a TFLite model
// (tables, vectors of scalars / tables, strings) without generated code.
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "ilnet/error.hpp"

namespace ilnet::nn {

class FlatBuffer {
 public:
  FlatBuffer(std::vector<std::uint8_t> bytes, std::string origin) : bytes_(std::move(bytes)), origin_(std::move(origin)) {}

  struct Table {
    const FlatBuffer* fb;
    std::size_t pos;

    // Byte position of field `i`'s data in the buffer; 0 when absent.
    std::size_t field(int i) const {
      const std::size_t vt = pos - std::size_t(std::int64_t(fb->read<std::int32_t>(pos)));
      const std::uint16_t vt_size = fb->read<std::uint16_t>(vt);
      const std::size_t entry = 4 + 2 * std::size_t(i);
      if (entry + 2 > vt_size) return 0;
      const std::uint16_t off = fb->read<std::uint16_t>(vt + entry);
      return off ? pos + off : 0;
    }
    template <typename T>
    T scalar(int i, T fallback = T()) const {
      const std::size_t p = field(i);
      return p ? fb->read<T>(p) : fallback;
    }
    bool has(int i) const { return field(i) != 0; }
    Table table(int i) const {
      const std::size_t p = field(i);
      if (!p) fb->corrupt("missing table field");
      return {fb, fb->deref(p)};
    }
    // Vector field: (element count, position of element 0); (0, 0) when absent.
    std::pair<std::size_t, std::size_t> vector(int i) const {
      const std::size_t p = field(i);
      if (!p) return {0, 0};
      const std::size_t v = fb->deref(p);
      const std::uint32_t n = fb->read<std::uint32_t>(v);
      return {n, v + 4};
    }
    template <typename T>
    std::vector<T> scalars(int i) const {
      const auto [n, first] = vector(i);
      fb->check(first, n * sizeof(T));
      std::vector<T> out(n);
      if (n) std::memcpy(out.data(), fb->bytes_.data() + first, n * sizeof(T));
      return out;
    }
    std::vector<Table> tables(int i) const {
      const auto [n, first] = vector(i);
      std::vector<Table> out;
      for (std::size_t k = 0; k < n; ++k) out.push_back({fb, fb->deref(first + 4 * k)});
      return out;
    }
    std::string string(int i) const {
      const auto [n, first] = vector(i);
      fb->check(first, n);
      return n ? std::string(reinterpret_cast<const char*>(fb->bytes_.data() + first), n) : std::string();
    }
  };

  Table root() const { return {this, deref(0)}; }
  const std::uint8_t* data(std::size_t pos, std::size_t n) const {
    check(pos, n);
    return bytes_.data() + pos;
  }

  template <typename T>
  T read(std::size_t pos) const {
    check(pos, sizeof(T));
    T v;
    std::memcpy(&v, bytes_.data() + pos, sizeof(T));
    return v;
  }
  [[noreturn]] void corrupt(const std::string& what) const {
    throw Error(origin_ + ": corrupt or not a TFLite flatbuffer (" + what + ")");
  }

 private:
  std::size_t deref(std::size_t pos) const { return pos + read<std::uint32_t>(pos); }
  void check(std::size_t pos, std::size_t n) const {
    if (pos > bytes_.size() || n > bytes_.size() - pos) corrupt("offset out of range");
  }
  std::vector<std::uint8_t> bytes_;
  std::string origin_;
};

}  // namespace ilnet::nn
