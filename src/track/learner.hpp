#pragma once
// Online training of the two heads (paper IV.A, IV.D; MDNet's learner): the
// object head by SGD with hard negative mining, the localisation head by
// SGD on random mini-batches of its five classes.
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "heads.hpp"
#include "ilnet/tracker_params.hpp"
#include "sample_store.hpp"

namespace ilnet::track {


class HeadLearner {
 public:
  // Heads on `dim`-float features: the object head (2 classes) and, when
  // `localisation`, the localisation head (kLocalisationClasses, localisation.hpp). Builds their kernels
  // for the training batch sizes now, not while tracking.
  HeadLearner(const LearnerParams& params, int dim, std::uint64_t seed, bool localisation, const SgdParams& warm_sgd);

  // Memory for mining among up to n negatives, touched now rather than
  // while tracking (fresh memory costs page faults).
  void reserve_negatives(std::size_t n);

  // Both heads as new ones of this seed.
  void reset(std::uint64_t seed);

  const Mlp& object() const { return *object_; }
  // Null when built without the localisation head.
  const Mlp* localisation() const { return localisation_.get(); }

  // Object-vs-background logit margin of each row: > 0 means probability > 0.5.
  std::vector<float> object_margin(const Samples& s) const;

  // MDNet's loop: each iteration batch_positives positives and the
  // batch_negatives highest-scoring of negative_candidates negatives.
  // Does nothing without positives or negatives.
  void train_object(const RowSet& pos, const RowSet& neg, int iterations, const SgdParams& sgd, std::mt19937_64& rng);

  // Random mini-batches of labelled rows; nothing with fewer than 5 rows or
  // without the localisation head.
  void train_localisation(const RowSet& loc, int iterations, const SgdParams& sgd, std::mt19937_64& rng);

 private:
  // The rows copied into one contiguous mini-batch.
  const float* gather(const std::vector<const float*>& rows);

  LearnerParams p_;
  int dim_;
  std::unique_ptr<Mlp> object_, localisation_;
  std::vector<float> batch_;
  Mlp::RankingRows ranked_;  // train_object()'s negatives, prepared for ranking
};

}  // namespace ilnet::track
