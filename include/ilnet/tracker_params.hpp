#pragma once
// The documented parameters of the CNN trackers: ILNET (the paper) and its
// baseline MDNet_N. Every member defaults to the paper's (and py-MDNet's)
// value or to the project's measured default (README, Accuracy); the same
// members are settable by name (TrackerOptions::params, `ilnet trackers
// --params`). Build trackers from them with create_ilnet() / create_mdnet()
// (tracker.hpp).
#include <string>
#include <vector>

namespace ilnet {

// How training samples and candidates are drawn (MDNet's generators). Sizes
// vary as in MATLAB MDNet's gen_samples, 1.05^(scale * r); py-MDNet's
// SampleGenerator takes its scale as the base instead (size * scale^r), so
// its values (positives 1.3, negatives 1.6, regression 1.6) span wider
// sizes there than the same numbers here (README, The ILNET tracker:
// measured, and not better here).
enum class SampleKind {
  kGaussian,  // centre + trans * mean(w, h) * clip(N(0, .5), -1, 1); size * 1.05^(scale * clip(N(0, .5), -1, 1))
  kUniform,   // centre + trans * mean(w, h) * U(-1, 1); size * 1.05^(scale * U(-1, 1))
  kWhole,     // anywhere in the image; size * 1.05^(scale * U(-1, 1))
};

struct SamplerParams {
  SampleKind kind = SampleKind::kGaussian;
  double trans = 0.1;
  double scale = 1.3;
  double aspect = 1.0;  // > 1: width and height each also times aspect^U(-1, 1) (py-MDNet's aspect)
};

// A sampler and the IoU range with the box it samples around that a sample
// must fall in.
struct SampleRule {
  SamplerParams sampler;
  double iou_min = 0.0, iou_max = 1.0;
};

// SGD of the heads (MDNet's).
struct SgdParams {
  float learning_rate = 5e-4f;  // MDNet's lr_init (lr_update 1e-3 online)
  float last_layer_multiplier = 10.f;  // MDNet: fc6 learns 10x faster
  float momentum = 0.9f;
  float weight_decay = 5e-4f;
  float gradient_clip = 10.f;  // on the gradient's global L2 norm, as py-MDNet
};

// Mini-batches and hard negative mining of the heads' training (MDNet's).
struct LearnerParams {
  int batch_positives = 32;        // mini-batch: 32 positives + 96 mined negatives = 128
  int batch_negatives = 96;
  int negative_candidates = 1024;  // hard negative mining pool per iteration
  int batch_localisation = 65;     // fc7-9 mini-batch (13 per class)
  // Where the CPU has native bfloat16 dot products (AVX-512 BF16 or AMX, as
  // for the mining's ranking), each SGD step's first-layer products (64% of
  // its arithmetic at ILNET's 1,368 inputs) take bfloat16 inputs with float
  // sums (mixed precision); the weights and their update stay float.
  // Elsewhere, and when false: float. ILNET's first frame alone on 2 AVX-512
  // BF16 cores 0.77 -> 0.73 s, but development set, 3 seeds (README,
  // Accuracy): AUC 0.675 -> 0.666, lower in each seed (Bird1 0.101 -> 0.010,
  // DragonBaby and Deer -0.04): off.
  bool bf16_training = false;
};

enum class ScaleFilterUse { kOff, kReported, kTracked };

// What both trackers share: backbone, heads training and the online update
// (MDNet's long- and short-term memories, paper IV.D).
struct OnlineParams {
  std::string backbone = "mobilenetv3";  // see `ilnet models`
  std::string backbone_model;            // model file; empty: the backbone's default
  std::string models_dir;                // folder of the default model files; empty: default_models_dir()
  SgdParams init_sgd{5e-4f};             // first frame
  SgdParams update_sgd{1e-3f};           // online updates
  LearnerParams learner;                 // mini-batches and hard negative mining
  int update_iterations = 10;
  int long_term_interval = 10;           // frames between long-term updates
  int long_term_frames = 100;            // positives kept
  int short_term_frames = 20;            // negatives kept; positives of a short-term update
  double success_threshold = 0.5;        // object probability
  // Positives, first frame and online: IoU >= 0.7 around the target.
  SampleRule positives{{SampleKind::kGaussian, 0.1, 1.3}, 0.7, 1.0};
  // Of the first frame's samples, these many are kept in the memory the
  // online updates draw from (py-MDNet: as many as a later frame adds).
  int first_frame_positives_kept = 50;
  int first_frame_negatives_kept = 200;
  // The first frame's positives (the one frame known to be right) stay in
  // the memory for good and join every update, short-term ones included,
  // instead of leaving it after long_term_frames (MDNet). ILNET,
  // development set, 6 seeds (README, Accuracy): AUC 0.684 -> 0.687, level,
  // and the confidence's ROC AUC 0.885 -> 0.844: off.
  bool keep_first_frame = false;
  // Bounding-box regression (MDNet's): a ridge regressor from the feature
  // of the final box to the offsets onto the target, trained on the first
  // frame; it moves the reported box of each located frame (the tracker's
  // own state keeps the unregressed box, as MDNet does), within +-max_shift
  // of the size and a factor of max_scale.
  bool box_regression = false;
  double box_regression_alpha = 1.0;  // ridge penalty, relative to the features' mean variance x samples
  int box_regression_samples = 500;
  SampleRule box_regression_rule{{SampleKind::kUniform, 0.3, 1.5}, 0.6, 1.0};  // py-MDNet's
  double box_regression_max_shift = 0.2, box_regression_max_scale = 1.15;
  // DSST's scale filter (Danelljan et al. 2014; src/track/scale_filter.hpp):
  // a correlation filter over 33 sizes (steps of 1.02) of gradient-histogram
  // patches at the located box's centre, learning online (rate
  // scale_filter_rate, DSST's 0.025) from the frames whose samples are
  // stored. It estimates the size from how the target's look changes with
  // scale, where the object head scores sizes within a few percent nearly
  // alike and is biased (README, Accuracy: the size is where the AUC is
  // lost). kReported: the reported box takes its size (the regressed box's
  // aspect and centre kept; the tracking itself unchanged); kTracked: the
  // tracker's own box too (where the next frame searches, and the training
  // samples of later frames).
  ScaleFilterUse scale_filter = ScaleFilterUse::kOff;
  double scale_filter_rate = 0.025;
  // A second such filter over the box's aspect (33 aspects, steps of 1.02)
  // after the size's; the box then takes the filters' aspect too. Off: see
  // IlnetParams.
  bool scale_filter_aspect = false;
  // The size placed between the filter's levels by a parabola through its
  // response's peak, where whole levels (2% apart) would make the size a
  // random walk of 2% steps.
  bool scale_filter_sub_level = true;
};

// Paper IV.B-D.
struct IlnetParams : OnlineParams {
  // Development set (README, Accuracy): the regressor, seed 0: AUC 0.592 ->
  // 0.642; the scale filter's size reported, 6 seeds: 0.684 -> 0.693 (the
  // same tracking; tracked too: 0.693, Bird1 lost in more seeds; with the
  // aspect filter, 3 seeds: 0.698 -> 0.684).
  IlnetParams() { box_regression = true, scale_filter = ScaleFilterUse::kReported; }
  // Three times MDNet's 30 (the paper raises the count). Development set,
  // 3 seeds: 50 (py-MDNet's) 0.661 -> 0.645, set AUC std 0.006 -> 0.026.
  int init_iterations = 90;
  std::vector<double> init_scales = {1.0, 1.2, 1.0 / 1.2};  // maps of the first frame, one per scale
  // First-frame and fine-step maps: 139x139 inputs (the paper's; 107 to
  // 299). Development set, 3 seeds (README, Accuracy): 203, twice the
  // context, fits loose boxes better (FaceOcc1 +0.08) but puts the other
  // jogger into the positives (Jogging-1 0.647 -> 0.279): 0.663 -> 0.645.
  int map_input = 139;
  // The first frame's maps (139x139 at every scale, and the search-region
  // map) are forwarded this many times (1: once, the paper; at most 8), the
  // k-th copy's crops shifted by half a scale-1 cell diagonally, across,
  // then down, then (copies 5-8) by the quarter-cell diagonals, and the
  // training samples are spread over them. A stride-16 network is not
  // shift-invariant: interpolating one map gives the heads only blends of
  // the cells of one alignment, while a later frame shows the target at any
  // alignment to its cells. Development set, 3 seeds: see jump_hold; 8
  // copies 0.663 -> 0.659, level, for twice the first-frame forwards.
  int init_phases = 4;
  // Besides those, the first frame's maps are forwarded this many times more
  // from a copy of the frame blurred around the target (a Gaussian of
  // init_blur_sigma network pixels, so the same blur relative to the target
  // at any size), at the first alignments again, and the training samples are
  // spread over these copies too. The first frame is the only labelled view:
  // without such copies the heads never see the target blurred, as motion
  // blur shows it (online trackers such as ECO and DiMP augment their first
  // frame with blur for this). 0: none; at most 4. Development set (README,
  // Accuracy), 2 copies: 6 seeds AUC 0.659 -> 0.666, P@20 0.880 -> 0.890,
  // set AUC std 0.012 -> 0.006 (3 seeds on an AVX2 machine: 0.661 -> 0.663);
  // the first frame alone ~0.03 s longer (0.81-0.83 s -> 0.84-0.86 s).
  int init_blur_copies = 2;
  double init_blur_sigma = 2.0;
  // And this many more from copies of the frame whose surroundings of the
  // target are another part of the same frame (moved by one search region
  // right, left, down, up; blended in over two init_context_margin of the
  // target's size beyond the box), at the alignments that follow the
  // blurred copies' (copy k at alignment k modulo init_phases). The cells'
  // receptive fields see far beyond a small target: trained on one view of
  // its surroundings, the object head may learn them (Bird1's wings, which
  // the box leaves out) rather than the target. 0: none; at most 4.
  // Development set, 3 seeds (README, Accuracy), 2 copies: AUC 0.675 ->
  // 0.675, and Bird1's frame 2 is lost all the same: off.
  int init_context_copies = 0;
  double init_context_margin = 0.25;
  // And this many more from copies of the frame turned about the target's
  // centre by +d, -d, +2d, -2d degrees (d = init_rotation_degrees), and
  // init_mirror_copies (0 or 1) more mirrored left to right about it, at the
  // alignments that follow. The first frame shows one pose; later frames
  // show it turned (in-plane rotation is OTB's most frequent attribute) and
  // deformed, and online trackers that learn from their first frame (ATOM,
  // DiMP) augment it with rotations and a flip for this. The box stays the
  // frame's own; the box regressor learns from the unturned copies only
  // (the turned target no longer fits the box). 0: none; at most 4
  // (mirrored: 1); d at most 22.5 (4 copies: +-45 degrees). Development
  // set, 6 seeds (README, Accuracy): 0.674 -> 0.677, P@20 0.899 -> 0.900,
  // seq. std 0.022 -> 0.017; without Bird1 0.708 -> 0.712. With the
  // mirror's pivot half a pixel off, Bird1 was kept in four seeds (0.686);
  // 3 seeds of that: the turned copies alone 0.670, the mirror alone
  // 0.681, 4 turned copies (+-10, +-20 degrees) and the mirror 0.677,
  // both 0.688. The first frame ~0.02 s longer.
  int init_rotation_copies = 2;
  double init_rotation_degrees = 10.0;
  int init_mirror_copies = 1;
  int init_positives = 500;
  // Half the first frame's positives are read as every later frame reads
  // its candidates (scale 1 from the search-region map, other scales from
  // the 139x139 maps), the other half from the 139x139 maps; off: all from
  // the 139x139 maps. The close negatives come from the search map, so with
  // positives from the 139 px maps alone the object head can tell the two
  // apart by the map a sample comes from (the maps' cells see other context
  // and padding) rather than by the target. Development set, 3 seeds
  // (README, Accuracy): 0.663 -> 0.658, the neighbour joins the joggers'
  // positives (Jogging-1 0.647 -> 0.561), and Bird1 is still lost on frame
  // 2 (its best candidate's object probability 0.043 -> 0.064): off.
  bool init_positives_like_search = false;
  // The same for the first frame's localisation samples. Development set, 3
  // seeds: alone 0.661, with init_positives_like_search 0.663, level: off.
  bool init_localisation_like_search = false;
  int init_localisation_per_class = 100;
  int init_close_negatives = 3000;       // interpolated from the first frame's search-region map
  int init_far_negatives = 96;           // forwarded 107x107 patches
  int first_frame_localisation_kept = 50;
  // Close negatives of the search map; a sixth as many again at other
  // scales from the 139x139 maps; far ones anywhere outside the search map.
  SampleRule close_negatives{{SampleKind::kUniform, 1.3, 0.0}, 0.0, 0.5};
  SampleRule scaled_close_negatives{{SampleKind::kUniform, 0.4, 3.7}, 0.0, 0.5};
  SampleRule far_negatives{{SampleKind::kWhole, 0.0, 1.2}, 0.0, 0.5};
  SampleRule update_negative_rule{{SampleKind::kUniform, 1.3, 0.0}, 0.0, 0.3};
  int far_negative_batch = 8;            // patches per forward pass
  // Negatives anywhere in a larger map of the first frame (context_input
  // pixels a side, twice the search region's side by default: four times
  // its area) outside the search map: the look-alikes a few target sizes
  // away that MDNet's whole-image negatives hold and ILNET's 96 forwarded
  // patches rarely hit. 0: none.
  int context_negatives = 0;
  int context_input = 607;
  double localisation_shift = 0.1;       // fraction of (w, h) a patch is moved for each class
  double localisation_sigma = 0.03;      // spread of each class's Gaussian, fraction of the size
  double search_factor = 299.0 / 75.0;   // search region (w, h) multiples: 299 px when the target spans 75
  int search_input = 299;
  int grid_radius = 6;                   // 13 x 13 = 169 candidates, k = -6..6 cells
  int coarse_top = 5;                    // vote among the 5 best object candidates (0: all of them, the paper)
  // While tracking, a frame without coarse object candidates (none above
  // success_threshold) still runs the fine step around the vote of this
  // many best coarse candidates, and is lost only when the fine step finds
  // no object either (0: lost at once, the paper). The grid's candidates
  // have the last box's size and one cell's spacing; the fine step's
  // displaced and rescaled samples fit a target whose look or size moved
  // better (Bird1 frame 2: best coarse 0.0005, while the bird, 7 px away,
  // flaps its wings). Lost at once, each such frame starts a loss whose
  // next detections wait for confirmation, and a target that misses every
  // other frame is never confirmed while the box stays put. At most
  // coarse_top of them vote, as object candidates do. MDNet moves on
  // every frame; ILNET moves when the fine step agrees.
  // Development set, 6 seeds (README, Accuracy), 5: AUC 0.677 -> 0.684,
  // P@20 0.900 -> 0.914, Bird1 0.078 -> 0.199 (the other 17 level); frames
  // on the target flagged lost 622 -> 407, frames off it 2063 -> 1483, of
  // which reported located 850 -> 1045 (183 of the 195 more on Bird1,
  // after it loses the bird).
  // Tried and removed: such a frame flagged lost, scored at its coarse
  // margin and untaught (AUC 0.683, ROC AUC 0.885 -> 0.806), and the
  // fallback while lost too (AUC 0.682, ROC AUC 0.849; README).
  int coarse_fallback = 5;
  double fine_scale = 1.05;              // fine-step maps at 1.05 and 1/1.05 (scale 1: the search map)
  int fine_grid = 10;                    // 10 x 10 = 100 fine samples
  double fine_extent = 0.6;              // fine displacements span +-0.6 cell
  int fine_top = 3;                      // mean of the 3 best
  // The regressor's first-frame samples read scale 1 from the search-region
  // map (other scales from the 139x139 maps), as every later frame's box is
  // read when it is regressed, instead of from the 139x139 map at scale 1.
  // The two maps' cells see other context and padding: trained on the one
  // and applied to the other, the regressor moves the first frame's own box
  // by up to 0.1 in log size (on the development set's first frames).
  // Development set, 3 seeds (README, Accuracy): 0.661 -> 0.662, level: off.
  bool regression_like_search = false;
  // The fine step scores its samples on 139x139 maps alone, one more at
  // scale 1 beside those at 1/fine_scale and fine_scale, instead of taking
  // scale 1 from the search-region map: sizes are then compared on maps
  // of one kind (a 299 px map's cells see other context than a 139 px
  // map's). Training samples still come from the search map. It removes
  // the fine step's pull toward the 139 px maps' sizes (README, The ILNET
  // tracker), but development set, 3 seeds: 0.661 -> 0.653: off.
  bool fine_maps_alike = false;
  // Each fine sample's width times a and height divided by a, a =
  // fine_aspect^clip(N(0, 0.5), -1, 1): the box's aspect follows a deforming
  // target, by at most this factor a frame. 1: the first frame's aspect kept.
  double fine_aspect = 1.0;
  int update_positives = 30, update_localisation = 30, update_negatives = 100;
  // Coarse candidates the object head scored above success_threshold that
  // overlap the frame's box by less than update_negative_rule.iou_max (a
  // look-alike beside the target) join the frame's negatives: hard negatives
  // the uniform draw rarely hits.
  bool distractor_negatives = true;     // development set, seed 0: 0.592 -> 0.624 alone, 0.642 -> 0.661 with regression
  int max_search_input = 491;            // the search widens by search_widen_step px per lost frame up to this
  // Development set, 3 seeds (README, Accuracy): 32, MDNet's pace, keeps a
  // short occlusion's search near the place, but Deer's fast target is then
  // found late: AUC 0.675 -> 0.672.
  int search_widen_step = 64;
  // Re-detection (redetection.hpp): lost, the search also scans the whole
  // frame once widened to max_search_input, and only reacquire_frames
  // confident detections in a row, one mean size apart at most, end the
  // loss. Off: the first object candidate anywhere in the widened region
  // ends it.
  bool redetection = true;               // development set, 3 seeds: AUC 0.633 -> 0.637, seq. std 0.069 -> 0.050
  int reacquire_frames = 2;
  // Frames without a confident detection allowed between those that confirm
  // (0: they come in a row). A target whose look cycles, as a bird's wing
  // beat, may score as an object only every other frame while lost (Bird1
  // seed 4: detections at frames 4, 8, 10, 12, re-acquired at 13; with 1, at
  // 10). Development set, nine seeds (docs/ablation.md): 1 and 2 level (AUC
  // 0.703 and 0.704 against 0.703; frames lost 460 and 448 against 467):
  // off.
  int reacquire_gap = 0;
  // A confident detection within this many widths (and heights) of the
  // last box before the loss ends it at once: confirmation guards against a
  // look-alike elsewhere, and one found where the target was last seen is
  // no jump (MDNet moves on every frame, confident or not). Such a frame
  // teaches nothing and leaves the trusted box, even when it would have
  // confirmed a pending detection as well. Only with redetection.
  // Development set, 3 seeds (README, Accuracy), 1: AUC 0.675 -> 0.677
  // (Bird1 +0.09, Jogging-2 -0.05), seq. std 0.020 -> 0.027: off (0).
  double reacquire_near = 0.0;
  // Drift control: a located frame's samples are stored (its fine score
  // passing success_threshold) only when its box's centre moved at most
  // max_update_jump widths (and heights) from the last box, or from the last
  // trusted one with jump_hold (0: any jump). A switch to a look-alike shows
  // as such a jump, real motion seldom does: the OTB-100 ground truth moves
  // more than one size in 0.04% of its frames.
  double max_update_jump = 1.0;          // development set, 3 seeds: AUC 0.637 -> 0.645, seq. std 0.050 -> 0.035
  // jump_hold > 0: a jump is judged from the last box judged trusted, not
  // from the last box: after a switch to a look-alike the tracker follows it
  // smoothly and would learn it from the next frame on. Frames stay
  // untrusted until the box is back within max_update_jump of that box, or
  // for at most jump_hold located frames, after which the new place is
  // accepted. A re-detection after a loss is judged the same way. 0: only
  // the jump's own frame is left out. 20: the short-term memory's length.
  // Development set, 3 seeds, with init_phases = 4: AUC 0.646 -> 0.663,
  // seq. std 0.033 -> 0.016 (either alone: 0.640 / 0.643).
  int jump_hold = 20;
  // While held after a re-detection (the loss ended far from the last
  // trusted box, not yet accepted), each frame also searches the place of
  // the last trusted box, and its candidates win when the best of them
  // scores higher: the target that an occlusion hid while a look-alike was
  // re-acquired mostly comes back there. (Held after a jump while tracked,
  // as a fast target jumps, the search stays where the box is.) Development
  // set, 6 seeds: AUC 0.650 -> 0.659, P@20 0.864 -> 0.880 (Jogging-1 seeds
  // 3-5 0.436 -> 0.667; Deer -0.015).
  bool trusted_search = true;
  // The trusted place's candidates win whenever one of them is an object
  // (above success_threshold), not only when the best scores higher than
  // this frame's: the tracker held on a re-detection does not know whether
  // it found the target or a look-alike, an object where the target was
  // last trusted is by continuity the likelier target, and scores saturate
  // (Jogging-2 frames 60-62: the other jogger and the target 1.000 each).
  // Development set, 3 seeds (README, Accuracy): AUC 0.675 -> 0.672 (Deer
  // -0.066: a fast target rightly re-detected away from its old place): off.
  bool trusted_place_first = false;
  // Swap ablation (issue #9): each of ILNET's parts replaced by MDNet_N's.
  // All off (true for the two steps) is ILNET; none is meant for tracking.
  bool forward_candidates = false;       // the coarse grid candidates' features forwarded as patches, not interpolated
  bool forward_fine_candidates = false;  // the fine step's samples' features forwarded as patches
  bool forward_samples = false;          // training samples' features forwarded as patches
  int gaussian_candidates = 0;           // > 0: this many Gaussian candidates (MDNet's) instead of the grid
  double gaussian_candidate_trans = 0.6; // their spread, fraction of the mean size (MDNet's)
  bool localisation_move = true;         // the localisation head moves the coarse candidates
  bool fine_step = true;                 // the fine step; off: the coarse location and its best score
  // The reported confidence: sigmoid(confidence_slope * m + confidence_offset)
  // of the final box's margin m (the fine step's best three), Platt-scaled so
  // that it is the frequency of frames on the target (overlap > 0) at that
  // score: fitted on the development set (6 seeds of this default, 37,620
  // frames with a candidate, those the fallback kept or lost included;
  // bench/fit_confidence.py). Monotone in m: the ranking and `located` do
  // not depend on it.
  double confidence_slope = 0.0985, confidence_offset = 0.347;
};

// MDNet without offline training and bounding-box regression (MDNet_N; the
// regression is there with box_regression = true).
struct MdnetParams : OnlineParams {
  int init_iterations = 30;
  int init_positives = 500, init_negatives = 5000;  // negatives: half near the target, half anywhere
  SampleRule near_negatives{{SampleKind::kUniform, 1.0, 1.6}, 0.0, 0.5};
  SampleRule whole_negatives{{SampleKind::kWhole, 0.0, 1.2}, 0.0, 0.5};
  SampleRule update_negative_rule{{SampleKind::kUniform, 1.5, 1.2}, 0.0, 0.3};
  int candidates = 256;                  // Gaussian, trans 0.6, scale 1.05
  double candidate_trans = 0.6, candidate_trans_limit = 1.5;
  double candidate_scale = 1.05;         // sizes vary by 1.05^(candidate_scale * N(0, 0.5))
  int top = 5;
  int update_positives = 50, update_negatives = 200;
  int batch_forward = 8;                 // patches per forward pass (bounds memory)
};

}  // namespace ilnet
