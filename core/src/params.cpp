#include "mnav/core/params.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "mnav/core/error.hpp"

namespace mnav {

namespace {
// -?(D+(.D*)?|.D+)([eE][-+]?D+)?
bool decimal_syntax(const std::string& t) {
  std::size_t k = 0, n = t.size();
  auto digits = [&] {
    const std::size_t b = k;
    while (k < n && t[k] >= '0' && t[k] <= '9') ++k;
    return k - b;
  };
  if (k < n && t[k] == '-') ++k;
  const std::size_t whole = digits();
  std::size_t frac = 0;
  if (k < n && t[k] == '.') {
    ++k;
    frac = digits();
  }
  if (whole == 0 && frac == 0) return false;
  if (k < n && (t[k] == 'e' || t[k] == 'E')) {
    ++k;
    if (k < n && (t[k] == '-' || t[k] == '+')) ++k;
    if (digits() == 0) return false;
  }
  return k == n;
}
}  // namespace

bool parse_number(const std::string& text, double& value) {
  if (!decimal_syntax(text)) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (*end != '\0' || !std::isfinite(v)) return false;  // overflow: ERANGE with HUGE_VAL
  value = v;                                            // underflow (ERANGE, tiny v) is fine
  return true;
}

bool parse_integer(const std::string& text, long long& value) {
  std::size_t k = !text.empty() && text[0] == '-' ? 1 : 0;
  if (k == text.size()) return false;
  for (std::size_t j = k; j < text.size(); ++j)
    if (text[j] < '0' || text[j] > '9') return false;
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (*end != '\0' || errno == ERANGE) return false;
  value = v;
  return true;
}

ParamSpec ParamSpec::real(std::string name, double def, double lo, double hi, std::string unit,
                          std::string description) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::Double;
  s.default_value = def;
  s.min = lo;
  s.max = hi;
  s.unit = std::move(unit);
  s.description = std::move(description);
  return s;
}

ParamSpec ParamSpec::integer(std::string name, std::int64_t def, std::int64_t lo, std::int64_t hi,
                             std::string description) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::Int;
  s.default_value = def;
  s.min = static_cast<double>(lo);
  s.max = static_cast<double>(hi);
  s.description = std::move(description);
  return s;
}

ParamSpec ParamSpec::boolean(std::string name, bool def, std::string description) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::Bool;
  s.default_value = def;
  s.description = std::move(description);
  return s;
}

ParamSpec ParamSpec::text(std::string name, std::string def, std::vector<std::string> choices,
                          std::string description) {
  ParamSpec s;
  s.name = std::move(name);
  s.type = ParamType::String;
  s.default_value = std::move(def);
  s.choices = std::move(choices);
  s.description = std::move(description);
  return s;
}

void check_param_specs(const std::vector<ParamSpec>& specs, const std::string& what, const std::string& origin) {
  std::vector<std::string> seen;
  for (const ParamSpec& s : specs) {
    const std::string field = "params." + s.name;
    auto fail = [&](const std::string& msg) { throw Error(origin, field, what + ": " + msg); };
    if (s.name.empty()) throw Error(origin, "params", what + ": a parameter has an empty name");
    for (const auto& n : seen)
      if (n == s.name) fail("declared twice");
    seen.push_back(s.name);
    const bool typed = (s.type == ParamType::Bool && std::holds_alternative<bool>(s.default_value)) ||
                       (s.type == ParamType::Int && std::holds_alternative<std::int64_t>(s.default_value)) ||
                       (s.type == ParamType::Double && std::holds_alternative<double>(s.default_value)) ||
                       (s.type == ParamType::String && std::holds_alternative<std::string>(s.default_value));
    if (!typed) fail("default is not of the declared type " + std::string(to_string(s.type)));
    if (s.type == ParamType::Int || s.type == ParamType::Double) {
      const double d = s.type == ParamType::Int ? static_cast<double>(std::get<std::int64_t>(s.default_value))
                                                : std::get<double>(s.default_value);
      if (!std::isfinite(d)) fail("default is not finite");
      if (!(s.min <= s.max)) fail("range is empty");
      if (d < s.min || d > s.max) fail("default " + to_string(s.default_value) + " is outside its own range");
    }
    if (s.type == ParamType::String && !s.choices.empty()) {
      bool ok = false;
      for (const auto& c : s.choices) ok = ok || c == std::get<std::string>(s.default_value);
      if (!ok) fail("default '" + std::get<std::string>(s.default_value) + "' is not one of its choices");
    }
  }
}

const char* to_string(ParamType t) {
  switch (t) {
    case ParamType::Bool: return "bool";
    case ParamType::Int: return "int";
    case ParamType::Double: return "double";
    case ParamType::String: return "string";
  }
  return "?";
}

std::string to_string(const ParamValue& v) {
  struct {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const {
      // The shortest text that reads back as the same double ("0.2", not
      // "0.20000000000000001").
      char buf[64];
      const auto r = std::to_chars(buf, buf + sizeof buf, d);
      return std::string(buf, r.ptr);
    }
    std::string operator()(const std::string& s) const { return s; }
  } vis;
  return std::visit(vis, v);
}

namespace {

std::string range_text(const ParamSpec& s) {
  std::ostringstream os;
  os << "[" << s.min << ", " << s.max << "]";
  return os.str();
}

ParamValue parse_value(const ParamSpec& s, const std::string& text, const std::string& field) {
  switch (s.type) {
    case ParamType::Bool:
      if (text == "true" || text == "1" || text == "yes" || text == "on") return true;
      if (text == "false" || text == "0" || text == "no" || text == "off") return false;
      throw Error("", field, "expected true or false, got '" + text + "'");
    case ParamType::Int: {
      long long v = 0;
      if (!parse_integer(text, v)) throw Error("", field, "expected an integer, got '" + text + "'");
      if (static_cast<double>(v) < s.min || static_cast<double>(v) > s.max)
        throw Error("", field, "value " + text + " is outside " + range_text(s));
      return static_cast<std::int64_t>(v);
    }
    case ParamType::Double: {
      double v = 0;
      if (!parse_number(text, v)) throw Error("", field, "expected a finite decimal number, got '" + text + "'");
      if (v < s.min || v > s.max)
        throw Error("", field, "value " + text + " is outside " + range_text(s) +
                                   (s.unit.empty() ? "" : " " + s.unit));
      return v;
    }
    case ParamType::String:
      if (!s.choices.empty()) {
        for (const auto& c : s.choices)
          if (c == text) return text;
        std::string all;
        for (const auto& c : s.choices) all += (all.empty() ? "" : ", ") + c;
        throw Error("", field, "'" + text + "' is not one of: " + all);
      }
      return text;
  }
  throw Error("", field, "bad parameter type");
}

}  // namespace

Params Params::resolve(const std::vector<ParamSpec>& specs,
                       const std::map<std::string, std::string>& given,
                       const std::string& prefix) {
  Params p;
  for (const auto& s : specs) p.values_[s.name] = s.default_value;
  for (const auto& [name, text] : given) {
    const ParamSpec* spec = nullptr;
    for (const auto& s : specs)
      if (s.name == name) spec = &s;
    if (!spec) {
      std::string known;
      for (const auto& s : specs) known += (known.empty() ? "" : ", ") + s.name;
      throw Error("", prefix + name,
                  "unknown parameter (declared: " + (known.empty() ? "none" : known) + ")");
    }
    p.values_[name] = parse_value(*spec, text, prefix + name);
  }
  return p;
}

const ParamValue& Params::at(const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) throw Error("", name, "parameter not declared");
  return it->second;
}

double Params::get_double(const std::string& name) const {
  const auto& v = at(name);
  if (const auto* d = std::get_if<double>(&v)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&v)) return static_cast<double>(*i);
  throw Error("", name, "parameter is not a number");
}

std::int64_t Params::get_int(const std::string& name) const {
  const auto& v = at(name);
  if (const auto* i = std::get_if<std::int64_t>(&v)) return *i;
  throw Error("", name, "parameter is not an integer");
}

bool Params::get_bool(const std::string& name) const {
  const auto& v = at(name);
  if (const auto* b = std::get_if<bool>(&v)) return *b;
  throw Error("", name, "parameter is not a bool");
}

const std::string& Params::get_string(const std::string& name) const {
  const auto& v = at(name);
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  throw Error("", name, "parameter is not a string");
}

}  // namespace mnav
