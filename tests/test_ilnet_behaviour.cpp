// ILNET's behaviours on synthetic scenes (and Bird1's first frames):
// re-detection, drift control (jumps, jump_hold, the trusted place's
// search), the coarse fallback, and its options and swap ablation tracking
// deterministically. The synthetic scenes' trackers use light_ilnet_params()
// (cnn_scenes.hpp): these are tests of the rules, not of the defaults'
// accuracy, and a first frame at the defaults costs several times more.
#include <algorithm>
#include <map>
#include <optional>

#include "cnn_scenes.hpp"
#include "ilnet/data.hpp"
#include "ilnet/tracker.hpp"
#include "model_util.hpp"
#include "track/cnn_trackers.hpp"
#include "track/score_map_image.hpp"

using namespace ilnet;
using namespace ilnet::test;

// Re-detection: the target leaves the frame on the right and comes back far
// away on the left, beyond the widest search around where it left. With
// redetection ILNET says it is lost while the target is away and finds it
// again by scanning the frame; without, it never does.
TEST(CnnTrackers, IlnetRedetectsATargetThatReturnsElsewhere) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  const cv::Mat background = wide_background();
  const cv::Mat object = textured_object(cv::Scalar(250, 30, 30));
  auto frame_with_object_at = [&](int x, int y) {
    cv::Mat f = background.clone();
    const cv::Rect r = cv::Rect(x, y, object.cols, object.rows) & cv::Rect(0, 0, f.cols, f.rows);
    if (r.area() > 0) object(cv::Rect(r.x - x, r.y - y, r.width, r.height)).copyTo(f(r));
    return f;
  };
  // Frames 2-6 at x = 506..530 moving right, 7-14 away, 15-36 at x = 40.
  auto where = [](int i) { return i <= 5 ? cv::Point(500 + 6 * i, 150) : i <= 13 ? cv::Point(-1000, 150) : cv::Point(40, 170); };
  for (bool redetection : {true, false}) {
    TrackerOptions options = light_ilnet_options(4);
    options.params["redetection"] = redetection ? "true" : "false";
    auto t = create_tracker("ilnet", options);
    t->init(frame_with_object_at(500, 150), Box{500, 150, 40, 48});
    int lost_while_away = 0, found_at = 0;
    for (int i = 1; i < 36 && !(found_at && i > found_at + 3); ++i) {
      const cv::Point at = where(i);
      const TrackResult r = t->update(frame_with_object_at(at.x, at.y));
      if (i > 5 && i <= 13) lost_while_away += !r.located;
      if (i > 13 && !found_at && r.located && iou(r.box, Box{double(at.x), double(at.y), 40, 48}) > 0.5) found_at = i;
      if (found_at && i > found_at) {
        EXPECT_TRUE(r.located) << "frame " << i + 1 << ": found, then lost again";
      }
    }
    EXPECT_GE(lost_while_away, 6) << "redetection " << redetection << ": the target was away for 8 frames";
    if (redetection) {
      EXPECT_GT(found_at, 0) << "the returned target was never found";
      EXPECT_LE(found_at, 13 + 16) << "found late, at frame " << found_at + 1;  // a scan takes 16 frames here
    } else {
      EXPECT_EQ(found_at, 0) << "without redetection the widest search does not reach the target's new place";
    }
  }
}

// trusted_search: the target is hidden for six frames while a look-alike
// (its texture, another border) stands 2.1 widths away, beyond the normal
// search's reach but within the widened one; ILNET, lost, re-acquires the
// look-alike, a jump it does not trust. When the target comes back where
// it was trusted, the search of that place finds it again (with
// trusted_place_first too, which must not lose it: this scene does not
// tell the two rules apart); without it the tracker stays on the
// look-alike, the target out of its reach.
TEST(CnnTrackers, IlnetHeldOnALookAlikeSearchesWhereTheTargetWasTrusted) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  const cv::Mat background = wide_background();
  const cv::Mat object = textured_object(cv::Scalar(250, 30, 30));
  const cv::Mat look_alike = textured_object(cv::Scalar(30, 30, 250));  // the same texture, another border
  const Box target{300, 150, 40, 48};
  const Box other{384, 150, 40, 48};
  auto frame_at = [&](int i) {
    cv::Mat f = background.clone();
    if (i <= 3 || i >= 10) object.copyTo(f(cv::Rect(int(target.x), int(target.y), 40, 48)));
    if (i >= 4) look_alike.copyTo(f(cv::Rect(int(other.x), int(other.y), 40, 48)));
    return f;
  };
  for (const char* trusted : {"off", "on", "first"}) {
    const bool trusted_search = std::string(trusted) != "off";
    TrackerOptions options = light_ilnet_options(4);
    options.params["trusted_search"] = trusted_search ? "true" : "false";
    options.params["trusted_place_first"] = std::string(trusted) == "first" ? "true" : "false";
    auto t = create_tracker("ilnet", options);
    t->init(frame_at(0), target);
    bool on_other_while_hidden = false;
    int back_at = 0;  // first frame index >= 10 located on the target
    for (int i = 1; i <= 25; ++i) {
      const TrackResult r = t->update(frame_at(i));
      const bool on_target = r.located && iou(r.box, target) > 0.5;
      if (i <= 9) on_other_while_hidden |= r.located && iou(r.box, other) > 0.5;
      if (i >= 10 && on_target && !back_at) back_at = i;
      if (back_at && i > back_at) {
        EXPECT_TRUE(on_target) << "trusted search " << trusted << " frame " << i + 1 << ": back, then off again";
      }
    }
    EXPECT_TRUE(on_other_while_hidden) << "trusted search " << trusted << ": the look-alike was never taken";
    if (trusted_search) {
      EXPECT_GE(back_at, 10) << trusted << ": the target's return was never found";
      EXPECT_LE(back_at, 12) << trusted << ": found late, at frame " << back_at + 1;
    } else {
      EXPECT_EQ(back_at, 0) << "without the trusted place's search the target is out of reach";
    }
  }
}

// Drift control: a frame whose box jumped more than max_update_jump sizes
// from the last trusted one stores no samples. The scene moves 3 px a frame
// (0.075 widths): with the default bound every confident frame is collected,
// with a bound far below that step none of the 5 is (each is held, judged
// from the first box, for fewer than jump_hold = 20 frames), and the
// training-data stage never runs.
TEST(CnnTrackers, IlnetStoresNoSamplesFromFramesThatJumpedTooFar) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  const SyntheticScene scene = scene_for_cnn();
  auto training_time = [&](const std::string& bound) {
    TrackerOptions o = light_ilnet_options(1);
    if (!bound.empty()) o.params["max_update_jump"] = bound;
    auto t = create_tracker("ilnet", o);
    run(*t, scene, 6);
    return training_seconds(*t);
  };
  EXPECT_GT(training_time(""), 0.0) << "the default bound keeps a smoothly moving target's frames";
  EXPECT_EQ(training_time("0.000001"), 0.0) << "every frame moved more than a millionth of a width";
  EXPECT_GT(training_time("0"), 0.0) << "0: no bound";
}

// jump_hold: after a jump beyond max_update_jump, frames keep storing no
// samples until the box is back near the last trusted one, or for jump_hold
// located frames. The target moves 3 px a frame and, at frame 5, jumps 44 px
// more to the right: 47 px, 1.18 widths, beyond the bound (1 width) and
// within the coarse grid's reach (1.28 widths).
TEST(CnnTrackers, IlnetAfterAJumpStoresNoSamplesForJumpHoldFrames) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  const SyntheticScene before = scene_for_cnn();
  SyntheticScene after = before;
  after.start.x += 44;
  constexpr int kJump = 4;  // 0-based index of the first frame after the jump
  auto scene_frame = [&](int i) { return i < kJump ? before.frame(i) : after.frame(i); };
  auto scene_box = [&](int i) { return i < kJump ? before.box(i) : after.box(i); };
  // Per frame: whether it stored samples (the training-data stage ran), and
  // whether every frame was located on the target.
  auto stored = [&](int hold) {
    TrackerOptions o = light_ilnet_options(1);
    o.params["jump_hold"] = std::to_string(hold);
    auto t = create_tracker("ilnet", o);
    std::vector<bool> stored_at(before.frames, false);
    t->init(scene_frame(0), scene_box(0));
    for (int i = 1; i < before.frames; ++i) {
      const double was = training_seconds(*t);
      const TrackResult r = t->update(scene_frame(i));
      EXPECT_TRUE(r.located && iou(r.box, scene_box(i)) > 0.5) << "hold " << hold << " frame " << i + 1;
      stored_at[i] = training_seconds(*t) > was;
    }
    return stored_at;
  };
  auto first_stored_after_jump = [&](const std::vector<bool>& s) {
    for (int i = kJump; i < int(s.size()); ++i)
      if (s[i]) return i;
    return -1;
  };
  const auto held = stored(100);
  EXPECT_TRUE(held[kJump - 1]) << "frames before the jump store samples";
  EXPECT_EQ(first_stored_after_jump(held), -1) << "no frame after the jump came back: none stores samples";
  EXPECT_EQ(first_stored_after_jump(stored(3)), kJump + 3) << "3 frames held, the 4th accepted";
  EXPECT_EQ(first_stored_after_jump(stored(0)), kJump + 1) << "0: only the jump's own frame is left out";
}

// ILNET with `params` (seed 3) over the synthetic scene, twice: the same
// boxes both times, every frame located, mean IoU above 0.6. The first run's
// results.
std::vector<TrackResult> tracked_deterministically(const SyntheticScene& scene,
                                                   const std::map<std::string, std::string>& params) {
  std::string name;
  for (const auto& [k, v] : params) name += k + "=" + v + " ";
  TrackerOptions o{3};
  o.params = params;
  auto a = create_tracker("ilnet", o), b = create_tracker("ilnet", o);
  const auto ra = run(*a, scene, scene.frames), rb = run(*b, scene, scene.frames);
  double mean_iou = 0;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    EXPECT_EQ(ra[i].box, rb[i].box) << name << "frame " << i + 2;
    EXPECT_TRUE(ra[i].located) << name << "frame " << i + 2;
    mean_iou += iou(ra[i].box, scene.box(int(i) + 1)) / ra.size();
  }
  EXPECT_GT(mean_iou, 0.6) << name;
  return ra;
}

bool any_box_differs(const std::vector<TrackResult>& a, const std::vector<TrackResult>& b) {
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    if (!(a[i].box == b[i].box)) return true;
  return false;
}

// With light_ilnet_params(), the first-frame maps at fewer alignments than
// the default 4 (init_phases; 1: the paper's single forward), at 3 (the only
// count that shifts across but not down), and at 8 (the quarter-cell
// diagonals too): the same seeded, deterministic tracking of the synthetic
// target, and boxes that depend on the count.
TEST(CnnTrackers, IlnetSubCellAlignmentsTrackDeterministically) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  SyntheticScene scene = scene_for_cnn();
  scene.frames = 6;
  std::map<std::string, std::vector<TrackResult>> runs;
  for (const std::string phases : {"1", "2", "3", "4", "8"}) {
    auto params = light_ilnet_params();
    params["init_phases"] = phases;
    runs[phases] = tracked_deterministically(scene, params);
  }
  EXPECT_TRUE(any_box_differs(runs["1"], runs["4"])) << "the four alignments train the heads on other samples than one";
  EXPECT_TRUE(any_box_differs(runs["4"], runs["8"])) << "the quarter-cell alignments add no other samples";
  TrackerOptions o{3};
  o.params["init_phases"] = "9";
  EXPECT_NE(error_of([&] { create_tracker("ilnet", o); }).find("init_phases"), std::string::npos);
}

// The measured options: copies of the first-frame maps from the frame
// blurred around the target (init_blur_copies) and turned or mirrored about
// it (init_rotation_copies, init_mirror_copies), on by default, and, off by
// default, copies whose surroundings come from elsewhere in the frame
// (init_context_copies), the fine step scoring on 139 px maps alone
// (fine_maps_alike), the regressor trained on the search map at scale 1
// (regression_like_search),
// half the first-frame positives or localisation samples read from it
// (init_positives_like_search, init_localisation_like_search), and larger
// maps than 139 px (map_input). Against a plain run without any of them
// (light_ilnet_params() at two alignments), each tracks the synthetic target
// deterministically, its boxes differ, and the counts' and sizes' ranges are
// checked. init_localisation_like_search
// trains the localisation head alone, on other samples; with the two-tap
// trunk that head moves this easy target's candidates the same way either
// way (tried too: the target moving 5 and 3 px a frame instead of 3 and
// 1.5, and 4 alignments instead of 2), so only its determinism is checked.
TEST(CnnTrackers, IlnetMeasuredOptionsTrackDeterministically) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  SyntheticScene scene = scene_for_cnn();
  scene.frames = 6;
  auto plain_params = light_ilnet_params();  // without blurred, turned or mirrored copies
  plain_params["init_phases"] = "2";
  const auto plain = tracked_deterministically(scene, plain_params);
  const std::map<std::string, std::string> options = {
      {"init_blur_copies", "2"},           {"fine_maps_alike", "true"},
      {"regression_like_search", "true"},  {"init_positives_like_search", "true"},
      {"map_input", "171"},                {"init_context_copies", "2"},
      {"init_rotation_copies", "2"},       {"init_mirror_copies", "1"}};
  for (const auto& [name, value] : options) {
    auto params = plain_params;
    params[name] = value;
    EXPECT_TRUE(any_box_differs(plain, tracked_deterministically(scene, params))) << name << "=" << value
                                                                                  << " changes no box";
  }
  auto localisation_like = plain_params;
  localisation_like["init_localisation_like_search"] = "true";
  tracked_deterministically(scene, localisation_like);
  const std::map<std::string, std::string> out_of_range = {
      {"init_blur_copies", "5"}, {"map_input", "300"}, {"init_context_copies", "5"}, {"coarse_fallback", "-1"},
      {"reacquire_near", "-0.5"}, {"search_widen_step", "0"}, {"init_context_margin", "3"},
      {"init_rotation_copies", "5"}, {"init_mirror_copies", "2"}, {"init_rotation_degrees", "0"}};
  for (const auto& [name, value] : out_of_range) {
    TrackerOptions o{3};
    o.params[name] = value;
    EXPECT_NE(error_of([&] { create_tracker("ilnet", o); }).find(name), std::string::npos) << name;
  }
}

// The coarse grid's object probabilities on frame 2 (NaN where no candidate).
cv::Mat coarse_map_of_frame_2(const SyntheticScene& scene, const std::map<std::string, std::string>& params) {
  TrackerOptions o{3};
  o.params = params;
  auto t = create_tracker("ilnet", o);
  t->init(scene.frame(0), scene.box(0));
  t->update(scene.frame(1));
  for (const ScoreMap& m : t->diagnostics()->score_maps())
    if (m.name == "coarse") return m.probability.clone();
  ADD_FAILURE() << "no coarse score map";
  return {};
}

// The swap ablation's parts (issue #9): each one done MDNet_N's way still
// tracks, deterministically, and changes what it does: the boxes, or, for
// the coarse grid forwarded (whose vote the easy synthetic target may leave
// where the map's was), the grid's scores. Forwarding every patch costs
// ~5 ms each, so a short scene and few samples.
TEST(CnnTrackers, IlnetSwapAblationOptionsTrackDeterministically) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  SyntheticScene scene = scene_for_cnn();
  scene.frames = 3;
  const auto light = light_ilnet_params();
  const auto plain = tracked_deterministically(scene, light);
  auto with = [&](const char* option) {
    auto params = light;
    params[option] = "true";
    return params;
  };
  tracked_deterministically(scene, with("forward_candidates"));
  for (const char* option : {"forward_fine_candidates", "forward_samples"})
    EXPECT_TRUE(any_box_differs(plain, tracked_deterministically(scene, with(option))))
        << option << "=true changes no box";
  cv::Mat interpolated = coarse_map_of_frame_2(scene, light);
  cv::Mat forwarded = coarse_map_of_frame_2(scene, with("forward_candidates"));
  ASSERT_EQ(interpolated.size(), forwarded.size());
  cv::patchNaNs(interpolated, -1), cv::patchNaNs(forwarded, -1);
  EXPECT_GT(cv::norm(interpolated, forwarded, cv::NORM_INF), 1e-4) << "forward_candidates=true scores the grid alike";
}

// coarse_fallback: a frame without coarse object candidates runs the fine
// step before it starts a loss. While the target is in view the coarse grid
// finds it, so the option changes nothing; on a frame the target has left,
// the fine step runs too (its score map is there) and finds no object
// either, so the frame is still lost.
TEST(CnnTrackers, IlnetCoarseFallbackRunsTheFineStepOnlyWithoutObjectCandidates) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  SyntheticScene scene = scene_for_cnn();
  scene.frames = 3;
  const auto light = light_ilnet_params();
  auto with_fallback = light;
  with_fallback["coarse_fallback"] = "5";
  const auto plain = tracked_deterministically(scene, light);
  const auto fallback = tracked_deterministically(scene, with_fallback);
  ASSERT_EQ(plain.size(), fallback.size());
  for (std::size_t i = 0; i < plain.size(); ++i) EXPECT_EQ(plain[i].box, fallback[i].box) << "frame " << i + 2;

  const cv::Mat background = wide_background();
  cv::Mat first = background.clone();
  textured_object(cv::Scalar(250, 30, 30)).copyTo(first(cv::Rect(300, 150, 40, 48)));
  for (const char* fallback_top : {"0", "5"}) {
    TrackerOptions o{3};
    o.params = light;
    o.params["coarse_fallback"] = fallback_top;
    auto t = create_tracker("ilnet", o);
    t->init(first, Box{300, 150, 40, 48});
    const TrackResult r = t->update(background);
    EXPECT_FALSE(r.located) << "coarse_fallback " << fallback_top << ": the target has gone";
    bool fine_ran = false;
    for (const ScoreMap& m : t->diagnostics()->score_maps()) fine_ran |= m.name == "fine";
    EXPECT_EQ(fine_ran, std::string(fallback_top) != "0") << "coarse_fallback " << fallback_top;
  }
}

// coarse_fallback, on Bird1 (skipped without ../shared): the flapping
// bird's frames 2 and 3 leave every coarse grid candidate below 0.5. On
// frame 2 the fine step finds the bird: with the fallback (the default, 5)
// the frame is located and moves the box; without it (0) it is lost and
// keeps the first frame's box. A frame the fallback located starts no
// loss, so frame 3 runs the fallback's fine step again (it finds nothing
// above 0.5 there since the engine's global average pool sums in double,
// the last bits of every forward moved; the bird is re-acquired later).
TEST(CnnTrackers, IlnetFallbackKeepsBird1sFramesWithoutCoarseCandidates) {
  ILNET_REQUIRE_SHARED();
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  const fs::path dir = shared_dir() / "data" / "dev" / "Bird1";
  if (!fs::is_directory(dir)) GTEST_SKIP() << dir << " is absent";
  const Sequence seq = load_otb_sequence(dir);
  // The named map's highest candidate probability; empty without one.
  auto best_of = [](const std::vector<ScoreMap>& maps, const std::string& name) -> std::optional<double> {
    for (const ScoreMap& m : maps)
      if (m.name == name)
        if (const auto range = probability_range(m)) return range->second;
    return std::nullopt;
  };
  for (const char* fallback : {"5", "0"}) {
    const bool on = std::string(fallback) != "0";
    TrackerOptions o{0};
    o.params = {{"coarse_fallback", fallback}};
    auto t = create_tracker("ilnet", o);
    auto frames = open_frames(seq);
    cv::Mat frame;
    frames->next(frame);
    t->init(frame, seq.groundtruth[0]);
    const Box last = seq.groundtruth[0];
    ASSERT_TRUE(frames->next(frame));
    const TrackResult r = t->update(frame);
    const auto maps = t->diagnostics()->score_maps();
    const auto coarse = best_of(maps, "coarse");
    ASSERT_TRUE(coarse) << "no coarse map";
    ASSERT_LE(*coarse, 0.5) << "frame 2 has a coarse object candidate: nothing to test";
    EXPECT_EQ(r.located, on) << "coarse_fallback " << fallback;
    EXPECT_EQ(best_of(maps, "fine").value_or(0.0) > 0.5, on) << "coarse_fallback " << fallback;
    if (on) EXPECT_FALSE(r.box == last) << "the box did not follow the fine step";
    else EXPECT_EQ(r.box, last) << "a lost frame keeps the box";
    if (!on) continue;
    ASSERT_TRUE(frames->next(frame));
    t->update(frame);
    const auto third = t->diagnostics()->score_maps();
    const auto coarse3 = best_of(third, "coarse");
    ASSERT_TRUE(coarse3) << "frame 3: no coarse map";
    ASSERT_LE(*coarse3, 0.5) << "frame 3 has a coarse object candidate: nothing to test";
    EXPECT_TRUE(best_of(third, "fine").has_value())
        << "frame 3: the fallback's fine step did not run after a located frame";
  }
}

// reacquire_gap: after a short absence the target shows only every other
// frame (as a bird's wing beat or a blinking light can make it). Lost, each
// detection waits for confirmation; with the default (detections in a row)
// a miss drops it and the target is never re-acquired, while with a gap of
// one missed frame the second sighting confirms the first.
TEST(CnnTrackers, IlnetReacquiresATargetSeenEveryOtherFrameOnlyWithAGap) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  const cv::Mat background = wide_background();
  const cv::Mat object = textured_object(cv::Scalar(250, 30, 30));
  const Box target{300, 150, 40, 48};
  // Frames 2-3 shown, 4-5 hidden, from frame 6 on shown on even frames only.
  auto shown = [](int frame) { return frame <= 3 || (frame >= 6 && frame % 2 == 0); };
  auto frame_at = [&](int frame) {
    cv::Mat f = background.clone();
    if (shown(frame)) object.copyTo(f(cv::Rect(int(target.x), int(target.y), 40, 48)));
    return f;
  };
  for (int gap : {0, 1}) {
    TrackerOptions options = light_ilnet_options(4);
    options.params["reacquire_gap"] = std::to_string(gap);
    auto t = create_tracker("ilnet", options);
    t->init(frame_at(1), target);
    int located_after_absence = 0;
    for (int frame = 2; frame <= 14; ++frame) {
      const TrackResult r = t->update(frame_at(frame));
      if (frame >= 6 && r.located) {
        ++located_after_absence;
        EXPECT_TRUE(shown(frame)) << "gap " << gap << ", frame " << frame << ": located on an empty frame";
        EXPECT_GT(iou(r.box, target), 0.5) << "gap " << gap << ", frame " << frame;
      }
    }
    if (gap == 0) {
      EXPECT_EQ(located_after_absence, 0) << "detections in a row never come";
    } else {
      EXPECT_GE(located_after_absence, 2) << "each second sighting should end the loss (frames 8 and 12)";
    }
  }
}
