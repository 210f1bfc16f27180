// The shape of a scenario file, checked on yaml-cpp's event stream before
// any node is built (internal to the core; scenario_yaml.cpp calls it).
#pragma once

#include <istream>
#include <string>

#include "mnav/core/scenario.hpp"

namespace mnav {

/// Reads every document of `in` as events and throws mnav::Error (`source`,
/// the field and its line) at the first thing a scenario file cannot hold:
/// an unknown field, a second document, a top level that is not a mapping,
/// a sequence longer than the format or `lim` allows, a collection where a
/// single value belongs.
void check_scenario_shape(std::istream& in, const std::string& source, const ScenarioLimits& lim);

}  // namespace mnav
