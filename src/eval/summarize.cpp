// A tracker's results over a dataset summarised: the OTB curves and AUC (mean
// over seeds), the seed spread, and how well its confidence and `located`
// flag tell frames on the target from frames off it.
#include <algorithm>
#include <cmath>
#include <set>

#include "ilnet/error.hpp"
#include "ilnet/report.hpp"
#include "ilnet/tracker.hpp"

namespace ilnet {

namespace {

double sample_std(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  double mean = 0, var = 0;
  for (double x : v) mean += x / v.size();
  for (double x : v) var += (x - mean) * (x - mean) / (v.size() - 1);
  return std::sqrt(var);
}

// What a run's flags and scores say against its overlaps (frames 2..N with a
// valid ground truth).
struct FrameVerdicts {
  std::vector<std::pair<double, bool>> scored;  // (score, on target)
  std::size_t on = 0, on_located = 0, off = 0, off_lost = 0;
  void add(const SequenceScore& score, const RunRecord& run) {
    for (std::size_t i = 1; i < score.overlap.size(); ++i) {
      if (score.overlap[i] < 0) continue;  // invalid ground truth or a missing line
      const bool on_target = score.overlap[i] > 0;
      if (i < run.scores.size() && !std::isnan(run.scores[i])) scored.push_back({run.scores[i], on_target});
      if (i < run.located.size()) {
        (on_target ? on : off) += 1;
        if (on_target && run.located[i]) ++on_located;
        if (!on_target && !run.located[i]) ++off_lost;
      }
    }
  }
};

FirstFailure first_failure(const SequenceScore& score, const RunRecord* run) {
  for (std::size_t i = 1; i < score.overlap.size(); ++i)
    if (score.overlap[i] == 0) {
      FirstFailure f{i + 1, std::nullopt};
      if (run && i < run->scores.size() && !std::isnan(run->scores[i])) f.score = run->scores[i];
      return f;
    }
  return {};
}

}  // namespace

std::vector<std::string> attribute_codes(const std::vector<Annotation>& annotations) {
  std::set<std::string> codes;
  for (const auto& a : annotations) codes.insert(a.attributes.begin(), a.attributes.end());
  return {codes.begin(), codes.end()};
}

std::optional<double> roc_auc(std::vector<std::pair<double, bool>> samples) {
  std::sort(samples.begin(), samples.end());
  double positives = 0, negatives = 0, rank_sum = 0;
  // Mann-Whitney: the sum of the positives' ranks, tied scores sharing their mean rank.
  for (std::size_t i = 0; i < samples.size();) {
    std::size_t j = i;
    while (j < samples.size() && samples[j].first == samples[i].first) ++j;
    const double mean_rank = (double(i + 1) + double(j)) / 2;
    for (std::size_t k = i; k < j; ++k) {
      if (samples[k].second) positives += 1, rank_sum += mean_rank;
      else negatives += 1;
    }
    i = j;
  }
  if (positives == 0 || negatives == 0) return std::nullopt;
  return (rank_sum - positives * (positives + 1) / 2) / (positives * negatives);
}

ScoringRules scoring_rules(const Annotation& a) {
  ScoringRules rules;
  switch (a.format) {
    case DatasetFormat::kLasot:
    case DatasetFormat::kTrackingNet: rules.protocol = Protocol::kPysot; break;
    case DatasetFormat::kGot10k: rules.protocol = Protocol::kGot10k; break;
    default: rules.protocol = Protocol::kOtb;
  }
  if (rules.protocol != Protocol::kOtb) rules.absent = a.absent;
  rules.width = a.width, rules.height = a.height;
  return rules;
}

Protocol dataset_protocol(const std::vector<Annotation>& annotations) {
  return annotations.empty() ? Protocol::kOtb : scoring_rules(annotations.front()).protocol;
}

TrackerSummary summarize(const TrackerResults& results, const std::vector<Annotation>& annotations) {
  if (results.seeds.empty()) throw Error("summarize: no results for " + results.name);
  TrackerSummary s;
  s.name = results.name;
  s.external = results.external;
  s.seeds = results.seeds.size();
  // scored: sequences with scores; timed: sequences run without ground truth to score them by.
  std::vector<const Annotation*> scored, timed;
  for (const auto& a : annotations) {
    if (!a.scored) {
      if (results.seeds.front().runs.count(a.name)) timed.push_back(&a);
    } else if (results.seeds.front().scores.count(a.name)) {
      scored.push_back(&a);
    } else {
      s.missing_sequences.push_back(a.name);
    }
  }
  if (scored.empty() && timed.empty()) throw Error("summarize: " + results.name + " has results for none of the sequences");
  s.scored = !scored.empty();
  std::vector<double> seed_aucs;
  for (const auto& seed : results.seeds) {
    if (scored.empty()) break;
    std::vector<Curves> curves;
    std::vector<const SequenceScore*> seed_scores;
    for (const auto* a : scored) {
      curves.push_back(seed.scores.at(a->name).curves);
      seed_scores.push_back(&seed.scores.at(a->name));
    }
    seed_aucs.push_back(average_curves(curves).auc());
    if (const auto m = got10k_measures(seed_scores)) {  // GOT-10k's scores only carry its IoUs
      if (!s.got10k) s.got10k = Got10kMeasures{};
      s.got10k->ao += m->ao / results.seeds.size(), s.got10k->sr50 += m->sr50 / results.seeds.size();
      s.got10k->sr75 += m->sr75 / results.seeds.size(), s.got10k->frames = m->frames;
    }
  }
  s.auc_std = sample_std(seed_aucs);

  std::map<std::string, Curves> seq_curves;
  FrameVerdicts verdicts;
  double frames_total = 0, time_total = 0, lost_total = 0, reacquired_total = 0, std_total = 0;
  bool any_run = false;
  std::vector<const Annotation*> covered(scored);
  covered.insert(covered.end(), timed.begin(), timed.end());
  for (const auto* a : covered) {
    const bool has_score = a->scored;
    std::vector<Curves> per_seed;
    std::vector<double> aucs;
    double fps_sum = 0, lost = 0, reacquired = 0, ao = 0;
    std::size_t fps_n = 0, runs = 0;
    SequenceSummary ss;
    for (const auto& seed : results.seeds) {
      const SequenceScore* score = has_score ? &seed.scores.at(a->name) : nullptr;
      if (score) {
        per_seed.push_back(score->curves);
        aucs.push_back(score->curves.auc());
        if (const auto m = got10k_measures({score})) ao += m->ao / results.seeds.size(), ss.ao = ao;
      }
      const auto r = seed.runs.find(a->name);
      const RunRecord* run = r == seed.runs.end() ? nullptr : &r->second;
      if (!run) continue;
      ++runs;
      if (score) {
        ss.first_failure.push_back(first_failure(*score, run));
        verdicts.add(*score, *run);
      }
      lost += double(std::count(run->located.begin(), run->located.end(), false));
      for (std::size_t i = 1; i < run->located.size(); ++i) reacquired += run->located[i] && !run->located[i - 1];
      if (run->frames > 1 && run->tracking_s > 0) {
        fps_sum += (run->frames - 1) / run->tracking_s;
        ++fps_n;
        frames_total += run->frames - 1;
        time_total += run->tracking_s;
      }
    }
    if (has_score) {
      seq_curves[a->name] = average_curves(per_seed);
      ss.auc = seq_curves[a->name].auc();
      ss.precision20 = seq_curves[a->name].precision20();
      ss.norm_precision_auc = seq_curves[a->name].norm_precision_auc();
      ss.auc_seed_std = sample_std(aucs);
      std_total += ss.auc_seed_std;
    }
    ss.scored = has_score;
    ss.frames = a->groundtruth.size();
    if (fps_n) ss.fps = fps_sum / fps_n;
    if (runs) {
      ss.lost_frames = lost / runs, lost_total += lost / runs, any_run = true;
      ss.reacquisitions = reacquired / runs, reacquired_total += reacquired / runs;
    }
    s.sequences[a->name] = ss;
  }
  if (!scored.empty()) {
    std::vector<Curves> all;
    for (const auto* a : scored) all.push_back(seq_curves[a->name]);
    s.curves = average_curves(all);
    s.auc = s.curves.auc();
    s.precision20 = s.curves.precision20();
    s.norm_precision_auc = s.curves.norm_precision_auc();
    s.sequence_seed_std = std_total / scored.size();
  }
  if (time_total > 0) s.fps = frames_total / time_total;
  if (any_run) s.lost_frames = lost_total, s.reacquisitions = reacquired_total;
  s.confidence_roc_auc = roc_auc(verdicts.scored);
  if (verdicts.on && verdicts.off) {
    s.located_on_target = double(verdicts.on_located) / verdicts.on;
    s.lost_off_target = double(verdicts.off_lost) / verdicts.off;
  }
  std::size_t runs = 0;
  for (const auto& seed : results.seeds)
    for (const auto& [name, run] : seed.runs) {
      (void)name;
      ++runs;
      for (const auto& [stage, secs] : run.stage_s) s.stage_s[stage] += secs;
    }
  for (auto& [stage, secs] : s.stage_s)
    secs /= stage::per_sequence(stage) ? double(std::max<std::size_t>(runs, 1)) : std::max(frames_total, 1.0);
  for (const auto& code : attribute_codes(annotations)) {
    std::vector<Curves> with;
    for (const auto* a : scored)
      if (std::count(a->attributes.begin(), a->attributes.end(), code)) with.push_back(seq_curves[a->name]);
    if (!with.empty()) s.attributes[code] = average_curves(with);
  }
  return s;
}

std::vector<TrackerSummary> score_results(const std::vector<std::pair<std::string, std::filesystem::path>>& results,
                                          const std::vector<Annotation>& annotations, bool strict,
                                          std::vector<std::string>& warnings) {
  std::vector<TrackerSummary> out;
  for (const auto& [name, path] : results) {
    TrackerResults r{name, false, {score_result_files(path, annotations, strict, warnings)}};
    out.push_back(summarize(r, annotations));
  }
  return out;
}

}  // namespace ilnet
