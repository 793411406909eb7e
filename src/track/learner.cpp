#include "learner.hpp"

#include <algorithm>
#include <numeric>

#include "localisation.hpp"

namespace ilnet::track {

namespace {
std::uint64_t object_seed(std::uint64_t seed) { return seed * 2 + 1; }
std::uint64_t localisation_seed(std::uint64_t seed) { return seed * 2 + 2; }
}  // namespace

HeadLearner::HeadLearner(const LearnerParams& params, int dim, std::uint64_t seed, bool localisation,
                         const SgdParams& warm_sgd)
    : p_(params), dim_(dim) {
  object_ = std::make_unique<Mlp>(dim_, 2, object_seed(seed));
  if (localisation) localisation_ = std::make_unique<Mlp>(dim_, kLocalisationClasses, localisation_seed(seed));
  object_->set_bf16_training(p_.bf16_training);
  if (localisation_) localisation_->set_bf16_training(p_.bf16_training);
  const std::size_t pool = std::size_t(std::max(p_.negative_candidates, 1));
  std::vector<float> zeros(pool * dim_, 0.f);
  std::vector<int> labels(pool, 0);
  std::vector<const float*> rows(pool, zeros.data());
  object_->prepare_ranking(rows.data(), int(pool), ranked_);
  object_->ranking_margin(ranked_, 0, int(pool), 1);
  object_->train_step(zeros.data(), labels.data(), p_.batch_positives + p_.batch_negatives, warm_sgd);
  if (localisation_) localisation_->train_step(zeros.data(), labels.data(), p_.batch_localisation, warm_sgd);
  reset(seed);  // the warm-up steps moved the weights
}

void HeadLearner::reserve_negatives(std::size_t n) {
  const std::vector<float> zeros(dim_, 0.f);
  const std::vector<const float*> rows(n + std::size_t(std::max(p_.negative_candidates, 1)), zeros.data());
  object_->prepare_ranking(rows.data(), int(rows.size()), ranked_);
}

void HeadLearner::reset(std::uint64_t seed) {
  object_->reset(object_seed(seed));
  if (localisation_) localisation_->reset(localisation_seed(seed));
}

std::vector<float> HeadLearner::object_margin(const Samples& s) const {
  return s.count() ? object_->margin(s.rows.data(), int(s.count()), 1) : std::vector<float>();
}

void HeadLearner::train_object(const RowSet& pos, const RowSet& neg, int iterations, const SgdParams& sgd,
                               std::mt19937_64& rng) {
  if (!pos.count() || !neg.count()) return;
  std::vector<const float*> pos_rows = pos.rows, neg_rows = neg.rows;
  std::shuffle(pos_rows.begin(), pos_rows.end(), rng);
  std::shuffle(neg_rows.begin(), neg_rows.end(), rng);
  std::size_t pos_at = 0, neg_at = 0;
  const std::size_t n_cand = std::min<std::size_t>(p_.negative_candidates, neg.count());
  const std::size_t n_neg = std::min<std::size_t>(p_.batch_negatives, n_cand);
  // Iteration it ranks the negatives it * n_cand .. (it + 1) * n_cand - 1 of
  // the shuffled order, cyclically: prepared once, with the first n_cand
  // repeated after the last so that every window is contiguous.
  std::vector<const float*> cyclic(neg_rows);
  cyclic.insert(cyclic.end(), neg_rows.begin(), neg_rows.begin() + n_cand);
  object_->prepare_ranking(cyclic.data(), int(cyclic.size()), ranked_);
  std::vector<const float*> batch_rows;
  std::vector<int> labels;
  std::vector<std::size_t> order(n_cand);
  for (int it = 0; it < iterations; ++it) {
    batch_rows.clear();
    labels.clear();
    for (int k = 0; k < p_.batch_positives; ++k, ++pos_at) {
      batch_rows.push_back(pos_rows[pos_at % pos_rows.size()]);
      labels.push_back(1);
    }
    const std::size_t first = neg_at % neg_rows.size();
    neg_at += n_cand;
    const auto score = object_->ranking_margin(ranked_, int(first), int(n_cand), 1);
    std::iota(order.begin(), order.end(), 0);
    std::partial_sort(order.begin(), order.begin() + n_neg, order.end(),
                      [&](std::size_t a, std::size_t b) { return score[a] > score[b]; });
    for (std::size_t k = 0; k < n_neg; ++k) {
      batch_rows.push_back(cyclic[first + order[k]]);
      labels.push_back(0);
    }
    object_->train_step(gather(batch_rows), labels.data(), int(labels.size()), sgd);
  }
}

void HeadLearner::train_localisation(const RowSet& loc, int iterations, const SgdParams& sgd, std::mt19937_64& rng) {
  if (!localisation_ || loc.count() < kLocalisationClasses) return;
  std::uniform_int_distribution<std::size_t> pick(0, loc.count() - 1);
  std::vector<const float*> batch_rows;
  std::vector<int> labels;
  for (int it = 0; it < iterations; ++it) {
    batch_rows.clear();
    labels.clear();
    for (int k = 0; k < p_.batch_localisation; ++k) {
      const std::size_t i = pick(rng);
      batch_rows.push_back(loc.rows[i]);
      labels.push_back(loc.labels[i]);
    }
    localisation_->train_step(gather(batch_rows), labels.data(), int(labels.size()), sgd);
  }
}

const float* HeadLearner::gather(const std::vector<const float*>& rows) {
  batch_.resize(rows.size() * dim_);
  for (std::size_t i = 0; i < rows.size(); ++i) std::copy(rows[i], rows[i] + dim_, batch_.data() + i * dim_);
  return batch_.data();
}

}  // namespace ilnet::track
