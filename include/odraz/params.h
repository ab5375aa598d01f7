// odraz/params.h: lobe parameters by name, as they come from the command line
// (`--alpha-x 0.1`) or from a scene's ODRAZ_materials_bsdf extension
// ("alpha_x": 0.1). Names are normalised to snake_case; a value is one number,
// three numbers (an RGB triple) or a string (a preset name, or true / false).
#pragma once

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "odraz/spectrum.h"

namespace odraz {

struct ParamValue {
  std::vector<float> numbers;
  std::string text;
};

// The error every parameter problem raises: one sentence naming the lobe and
// the parameter, e.g. "ward: alpha_x must be > 0, got -1".
struct ParamError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

inline std::string normalize_param_name(std::string_view name) {
  std::string s(name);
  std::replace(s.begin(), s.end(), '-', '_');
  return s;
}

// Parses "0.5" or "0.1,0.2,0.3" (any count of numbers; a string otherwise).
inline ParamValue parse_param_value(std::string_view text) {
  ParamValue v;
  std::string t(text);
  size_t pos = 0;
  bool numeric = !t.empty();
  std::vector<float> nums;
  while (numeric && pos <= t.size()) {
    const size_t comma = t.find(',', pos);
    const std::string part = t.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    char* end = nullptr;
    const double x = std::strtod(part.c_str(), &end);
    if (part.empty() || end != part.c_str() + part.size()) {
      numeric = false;
      break;
    }
    nums.push_back(float(x));
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  if (numeric) v.numbers = nums;
  else v.text = t;
  return v;
}

// Reads parameters of one lobe; remembers which were used so unknown names
// are reported instead of silently ignored.
class ParamReader {
 public:
  using Map = std::map<std::string, ParamValue>;
  ParamReader(std::string lobe, const Map& params) : lobe_(std::move(lobe)), params_(params) {}

  bool has(const std::string& name) const { return params_.count(name) != 0; }

  float number(const std::string& name, float fallback, float lo = -kFloatMax, float hi = kFloatMax) {
    used_.insert(name);
    const auto it = params_.find(name);
    if (it == params_.end()) return fallback;
    if (it->second.numbers.size() != 1) fail(name, "expects one number");
    const float x = it->second.numbers[0];
    if (!std::isfinite(x)) fail(name, "must be finite");
    if (x < lo || x > hi) fail(name, "must be in [" + fmt(lo) + ", " + fmt(hi) + "], got " + fmt(x));
    return x;
  }

  // One number (grey) or three (RGB), each within [lo, hi].
  Spectrum spectrum(const std::string& name, Spectrum fallback, float lo = 0.0f, float hi = kFloatMax) {
    used_.insert(name);
    const auto it = params_.find(name);
    if (it == params_.end()) return fallback;
    const auto& n = it->second.numbers;
    if (n.size() != 1 && n.size() != 3) fail(name, "expects one number or three (r,g,b)");
    const Spectrum s = n.size() == 1 ? Spectrum(n[0]) : Spectrum(n[0], n[1], n[2]);
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(s[c])) fail(name, "must be finite");
      if (s[c] < lo || s[c] > hi) fail(name, "must be in [" + fmt(lo) + ", " + fmt(hi) + "], got " + fmt(s[c]));
    }
    return s;
  }

  std::string text(const std::string& name, const std::string& fallback) {
    used_.insert(name);
    const auto it = params_.find(name);
    if (it == params_.end()) return fallback;
    if (it->second.text.empty()) fail(name, "expects a name");
    return it->second.text;
  }

  // A switch: the text true or false, or the number 1 or 0.
  bool boolean(const std::string& name, bool fallback) {
    used_.insert(name);
    const auto it = params_.find(name);
    if (it == params_.end()) return fallback;
    const ParamValue& v = it->second;
    if (v.text == "true") return true;
    if (v.text == "false") return false;
    if (v.text.empty() && v.numbers.size() == 1 && (v.numbers[0] == 1.0f || v.numbers[0] == 0.0f))
      return v.numbers[0] == 1.0f;
    fail(name, "must be true or false (or 1 or 0), got '" + (v.text.empty() ? describe_numbers(v.numbers) : v.text) +
                   "'");
  }

  // Raw access for parameters that may be a number or a preset name.
  const ParamValue* raw(const std::string& name) {
    used_.insert(name);
    const auto it = params_.find(name);
    return it == params_.end() ? nullptr : &it->second;
  }

  [[noreturn]] void fail(const std::string& name, const std::string& what) const {
    throw ParamError(lobe_ + ": " + name + " " + what);
  }
  [[noreturn]] void fail(const std::string& what) const { throw ParamError(lobe_ + ": " + what); }

  // Throws naming the first parameter that was given but never read.
  void finish() const {
    for (const auto& [k, v] : params_)
      if (!used_.count(k)) throw ParamError(lobe_ + ": unknown parameter '" + k + "'");
  }

 private:
  static std::string describe_numbers(const std::vector<float>& n) {
    std::string s;
    for (float x : n) s += (s.empty() ? "" : ",") + fmt(x);
    return s;
  }
  static std::string fmt(float x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", double(x));
    return buf;
  }
  std::string lobe_;
  const Map& params_;
  std::set<std::string> used_;
};

}  // namespace odraz
