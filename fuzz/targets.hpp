// Private: the fuzz targets of mnav_fuzz (driver.cpp).
#pragma once

#include <string>
#include <vector>

namespace mnav::fuzz {

/// What a target prepares once (files, a small trained model, a training
/// directory) in a scratch directory of its own.
struct Context {
  std::string dir;
};

struct Target {
  const char* name;
  void (*setup)(Context&);
  /// True when the input was accepted, false when it was refused with
  /// mnav::Error; any other exception propagates (a finding).
  bool (*run)(Context&, const std::string& input);
  std::vector<std::string> dictionary;  ///< tokens the mutator splices in
};

const std::vector<Target>& targets();

}  // namespace mnav::fuzz
