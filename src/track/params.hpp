#pragma once
// The CNN trackers' parameters by name: what --param NAME=VALUE sets and
// `ilnet trackers --params` lists. Every int, double and bool member of the
// Params structs that a user may reasonably change is here.
#include <map>
#include <string>
#include <vector>

#include "cnn_trackers.hpp"

namespace ilnet::track {

struct ParamInfo {
  std::string name, value, help;  // value: the current one, as --param takes it
};

std::vector<ParamInfo> describe_params(const IlnetParams& p);
std::vector<ParamInfo> describe_params(const MdnetParams& p);

// Sets each NAME=VALUE of `values`. Throws ilnet::Error naming the parameter
// for an unknown name (listing the known ones) or a value of the wrong kind
// or outside its range.
void set_params(IlnetParams& p, const std::map<std::string, std::string>& values);
void set_params(MdnetParams& p, const std::map<std::string, std::string>& values);

// Throws the ilnet::Error set_params would for the first member by name that
// lies outside its range (what the typed factories check).
void check_params(const IlnetParams& p);
void check_params(const MdnetParams& p);

}  // namespace ilnet::track
