#pragma once
// ILNET (the paper) and its baseline MDNet_N on one backbone, heads and
// samplers; their parameters are public (ilnet/tracker_params.hpp).
#include <memory>

#include "ilnet/backbone.hpp"
#include "ilnet/tracker.hpp"
#include "ilnet/tracker_params.hpp"

namespace ilnet::track {

using ilnet::IlnetParams;
using ilnet::MdnetParams;
using ilnet::OnlineParams;

// `model`: the network to run (shared, immutable); null: the one that
// params.backbone / backbone_model / models_dir name, loaded here.
std::unique_ptr<Tracker> make_ilnet(const IlnetParams& params, std::uint64_t seed, std::shared_ptr<const Model> model);
std::unique_ptr<Tracker> make_mdnet(const MdnetParams& params, std::uint64_t seed, std::shared_ptr<const Model> model);

}  // namespace ilnet::track
