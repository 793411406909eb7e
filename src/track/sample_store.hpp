#pragma once
// Training samples as rows of patch features, and the per-frame memory the
// online update draws from (MDNet's long- and short-term sets, paper IV.D).
#include <algorithm>
#include <cstdint>
#include <vector>

namespace ilnet::track {

// Rows of equal-length feature vectors. Buffers are cleared, not freed,
// between uses: first touches of fresh memory cost up to 3 ms per MB on
// virtual machines, as much as the arithmetic that fills it.
struct Samples {
  int dim = 0;
  std::vector<float> rows;
  std::vector<int> labels;  // localisation class per row (localisation samples)
  explicit Samples(int d = 0) : dim(d) {}
  std::size_t count() const { return dim ? rows.size() / dim : 0; }
  const float* row(std::size_t i) const { return rows.data() + i * dim; }
  void clear() { rows.clear(), labels.clear(); }
  // Room for n more rows; returns the first.
  float* grow(std::size_t n) {
    rows.resize(rows.size() + n * dim);
    return rows.data() + rows.size() - n * dim;
  }
  // Capacity for n rows, its memory touched now rather than while tracking.
  void reserve_touched(std::size_t n) {
    rows.resize(std::max(rows.size(), n * dim));
    labels.reserve(n);
    clear();
  }
  // The first min(limit, o.count()) rows of o (and their labels).
  void append(const Samples& o, std::size_t limit = SIZE_MAX) {
    dim = o.dim;
    const std::size_t n = std::min(o.count(), limit);
    rows.insert(rows.end(), o.rows.begin(), o.rows.begin() + n * o.dim);
    labels.insert(labels.end(), o.labels.begin(), o.labels.begin() + std::min(n, o.labels.size()));
  }
  // min(limit, o.count()) rows of o spread evenly over it (rows i * count /
  // n), so that a set ordered by class keeps every class.
  void append_spread(const Samples& o, std::size_t limit) {
    dim = o.dim;
    const std::size_t count = o.count(), n = std::min(count, limit);
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = k * count / n;
      rows.insert(rows.end(), o.row(i), o.row(i) + o.dim);
      if (i < o.labels.size()) labels.push_back(o.labels[i]);
    }
  }
};

// A training set: rows of Samples kept elsewhere, by reference.
struct RowSet {
  std::vector<const float*> rows;
  std::vector<int> labels;
  std::size_t count() const { return rows.size(); }
  void add(const Samples& s, std::size_t limit = SIZE_MAX) {
    const std::size_t n = std::min(s.count(), limit);
    for (std::size_t i = 0; i < n; ++i) rows.push_back(s.row(i));
    labels.insert(labels.end(), s.labels.begin(), s.labels.begin() + std::min(n, s.labels.size()));
  }
};

// The samples one frame contributed.
struct FrameMemory {
  explicit FrameMemory(int dim) : positives(dim), negatives(dim), localisation(dim) {}
  std::size_t frame = 0;
  Samples positives, negatives, localisation;
};

}  // namespace ilnet::track
