#pragma once
// ILNET's localisation classes (paper IV.A): where the target sits in a
// patch, how the coarse step moves a patch of each class (IV.C), and the
// patches that teach the classes (IV.B, IV.D).
#include <functional>
#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include "ilnet/box.hpp"

namespace ilnet::track {

enum LocalisationClass { kUp = 0, kDown, kLeft, kRight, kMiddle, kLocalisationClasses };

// The patch moved toward where `cls` says its target is, by shift x its
// width (left / right) or height (up / down); kMiddle leaves it. Requires
// 0 <= cls < kLocalisationClasses (else throws ilnet::Error), as does
// localisation_patches.
Box move_by_class(const Box& patch, int cls, double shift);

// Up to n patches of class `cls` around `target`: drawn as
// SampleKind::kGaussian (trans 2 x sigma, scale 0.5) around the target moved
// the other way by shift (a patch holding the target in its upper part lies
// lower than the target), each with IoU >= 0.7 with the target,
// kept as draw_samples keeps boxes (centre inside the image, sides >= 10 px)
// and accepted by `accept` (e.g. inside a feature map). Same rng state, same
// patches.
std::vector<Box> localisation_patches(const Box& target, int cls, int n, double shift, double sigma, cv::Size image,
                                      std::mt19937_64& rng, const std::function<bool(const Box&)>& accept);

}  // namespace ilnet::track
