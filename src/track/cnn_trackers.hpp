#pragma once
// ILNET (the paper) and its baseline MDNet_N on one backbone, heads and
// samplers. Parameters default to the paper's (and py-MDNet's) values.
#include <memory>
#include <string>

#include "ilnet/tracker.hpp"
#include "heads.hpp"
#include "samples.hpp"

namespace ilnet::track {

// What both trackers share: backbone, heads training and the online update
// (MDNet's long- and short-term memories, paper IV.D).
struct OnlineParams {
  std::string backbone = "mobilenetv3";  // see `ilnet models`
  std::string backbone_model;            // model file; empty: the backbone's default
  SgdParams init_sgd{5e-4f};             // first frame
  SgdParams update_sgd{1e-3f};           // online updates
  int batch_positives = 32;              // mini-batch: 32 positives + 96 mined negatives = 128
  int batch_negatives = 96;
  int negative_candidates = 1024;        // hard negative mining pool per iteration
  int batch_localisation = 65;           // fc7-9 mini-batch (13 per class)
  int update_iterations = 10;
  int long_term_interval = 10;           // frames between long-term updates
  int long_term_frames = 100;            // positives kept
  int short_term_frames = 20;            // negatives kept; positives of a short-term update
  double success_threshold = 0.5;        // object probability
};

// Paper IV.B-D.
struct IlnetParams : OnlineParams {
  int init_iterations = 90;
  std::vector<double> init_scales = {1.0, 1.2, 1.0 / 1.2};  // 139x139 maps of the first frame
  int init_positives = 500;
  int init_localisation_per_class = 100;
  int init_close_negatives = 3000;       // interpolated from the first frame's search-region map
  int init_far_negatives = 96;           // forwarded 107x107 patches
  double localisation_shift = 0.1;       // fraction of (w, h) a patch is moved for each class
  double localisation_sigma = 0.03;      // spread of each class's Gaussian, fraction of the size
  double search_factor = 299.0 / 75.0;   // search region (w, h) multiples: 299 px when the target spans 75
  int search_input = 299;
  int grid_radius = 6;                   // 13 x 13 = 169 candidates, k = -6..6 cells
  int coarse_top = 5;                    // vote among the 5 best object candidates (0: all of them, the paper)
  double fine_scale = 1.05;              // fine-step maps at 1.05 and 1/1.05 (scale 1: the search map)
  int fine_grid = 10;                    // 10 x 10 = 100 fine samples
  double fine_extent = 0.6;              // fine displacements span +-0.6 cell
  int fine_top = 3;                      // mean of the 3 best
  int update_positives = 30, update_localisation = 30, update_negatives = 100;
  int max_search_input = 491;            // the search widens by 64 px per lost frame up to this
};

// MDNet without offline training and bounding-box regression (MDNet_N).
struct MdnetParams : OnlineParams {
  int init_iterations = 30;
  int init_positives = 500, init_negatives = 5000;
  int candidates = 256;                  // Gaussian, trans 0.6, scale 1.05
  double candidate_trans = 0.6, candidate_trans_limit = 1.5;
  int top = 5;
  int update_positives = 50, update_negatives = 200;
  int batch_forward = 8;                 // patches per forward pass (bounds memory)
};

std::unique_ptr<Tracker> make_ilnet(const IlnetParams& params, std::uint64_t seed);
std::unique_ptr<Tracker> make_mdnet(const MdnetParams& params, std::uint64_t seed);

}  // namespace ilnet::track
