#pragma once
// Umbrella header of the ilnet library.
#include "ilnet/box.hpp"
#include "ilnet/data.hpp"
#include "ilnet/error.hpp"
#include "ilnet/evaluate.hpp"
#include "ilnet/otb_eval.hpp"
#include "ilnet/report.hpp"
#include "ilnet/run.hpp"
#include "ilnet/tracker.hpp"
