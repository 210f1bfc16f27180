// Declared, validated parameters for registry entries (OMPL's declareParam
// habit): every entry lists its parameters with type, default, range and
// unit, so configuration can be checked, listed by `mnav plugins`, and swept.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "mnav/core/export.hpp"

namespace mnav {

struct Registries;

enum class ParamType : std::uint8_t { Bool, Int, Double, String };

using ParamValue = std::variant<bool, std::int64_t, double, std::string>;

/// One declared parameter.
struct MNAV_CORE_API ParamSpec {
  std::string name;
  ParamType type = ParamType::Double;
  ParamValue default_value = 0.0;
  double min = -std::numeric_limits<double>::infinity();  ///< inclusive, Int/Double
  double max = std::numeric_limits<double>::infinity();   ///< inclusive, Int/Double
  std::string unit;                 ///< e.g. "m", "s", "rad/s", "" for none
  std::string description;
  std::vector<std::string> choices; ///< String: allowed values; empty = any

  static ParamSpec real(std::string name, double def, double lo, double hi,
                        std::string unit, std::string description);
  static ParamSpec integer(std::string name, std::int64_t def, std::int64_t lo,
                           std::int64_t hi, std::string description);
  static ParamSpec boolean(std::string name, bool def, std::string description);
  static ParamSpec text(std::string name, std::string def, std::vector<std::string> choices,
                        std::string description);
};

/// Checks a parameter list as declared (registries call it on add): names
/// non-empty and distinct, each default of its declared type, finite, within
/// its own range and among its choices. Throws mnav::Error (file `origin`,
/// field "params.NAME") naming `what` (e.g. "policy 'orca'").
MNAV_CORE_API void check_param_specs(const std::vector<ParamSpec>& specs, const std::string& what,
                                     const std::string& origin);

MNAV_CORE_API const char* to_string(ParamType t);
MNAV_CORE_API std::string to_string(const ParamValue& v);

/// The number grammar of every mnav text input (scenario and training
/// files, --param values): an optional '-', digits with an optional
/// fraction, or a fraction alone (".5"), then an optional exponent. Nothing
/// else: no '+', hex, inner or outer spaces, inf or nan. False when `text`
/// is not such a number or is too large for a double; a value too small
/// for one (1e-400) reads as its nearest subnormal or zero.
MNAV_CORE_API bool parse_number(const std::string& text, double& value);
/// An optional '-' and decimal digits that fit a long long.
MNAV_CORE_API bool parse_integer(const std::string& text, long long& value);

/// Values for a declared parameter list: every declared name has a value
/// (given or default). Reading an undeclared name or the wrong type throws.
class MNAV_CORE_API Params {
 public:
  Params() = default;

  /// Validates `given` (name -> text) against `specs`. Unknown names, values
  /// that do not parse, NaN/inf and out-of-range values throw mnav::Error
  /// with `field_prefix` + name as the field.
  static Params resolve(const std::vector<ParamSpec>& specs,
                        const std::map<std::string, std::string>& given,
                        const std::string& field_prefix = "params.");

  double get_double(const std::string& name) const;
  std::int64_t get_int(const std::string& name) const;
  bool get_bool(const std::string& name) const;
  const std::string& get_string(const std::string& name) const;
  const std::map<std::string, ParamValue>& values() const { return values_; }

  /// The registries whose create() is building the entry these parameters
  /// are for (nullptr when they were resolved outside a registry). A plugin
  /// that builds its own sensors or map encoders by name looks them up
  /// here, so an encoder a user's module registered beside it is found.
  const Registries* registries() const { return registries_; }
  void set_registries(const Registries* r) { registries_ = r; }

 private:
  const ParamValue& at(const std::string& name) const;
  std::map<std::string, ParamValue> values_;
  const Registries* registries_ = nullptr;
};

}  // namespace mnav
