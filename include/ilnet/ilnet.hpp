#pragma once
// Umbrella header of the ilnet library: every public header.
#include "ilnet/backbone.hpp"
#include "ilnet/box.hpp"
#include "ilnet/data.hpp"
#include "ilnet/error.hpp"
#include "ilnet/evaluate.hpp"
#include "ilnet/otb_eval.hpp"
#include "ilnet/output_files.hpp"
#include "ilnet/report.hpp"
#include "ilnet/run.hpp"
#include "ilnet/threads.hpp"
#include "ilnet/tracker.hpp"
#include "ilnet/tracker_params.hpp"
