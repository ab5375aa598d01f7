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

// A lobe parameter's declaration: its name, default, range and help, written
// once in the lobe's from_params(); ParamReader reads a value through it and,
// when describing, lists it for `odraz bsdf --help` and docs/lobes/.
namespace param {
struct Number {  // one number in [lo, hi]
  std::string_view name;
  float fallback, lo, hi;
  std::string_view help;
};
struct Colour {  // one number (grey) or r,g,b, each in [lo, hi]
  std::string_view name;
  float fallback, lo, hi;
  std::string_view help;
};
struct Switch {  // true | false (or 1 | 0)
  std::string_view name;
  bool fallback;
  std::string_view help;
};
// One of the names in `options`, "a|b alias|c": '|' separates the options,
// a space its aliases; get() returns the option's position.
struct Choice {
  std::string_view name;
  std::string_view fallback;
  std::string_view options;
  std::string_view help;
};
struct Text {  // a name or a path; empty when absent
  std::string_view name;
  std::string_view help;
};
struct Numbers {  // a list of numbers, read raw (e.g. a Lafortune lobe)
  std::string_view name;
  std::string_view help;
};
}  // namespace param

// One line of a lobe's parameter list: its name, default, range (or
// choices) and help.
struct ParamDoc {
  std::string name, fallback, range, help;
};

// Reads parameters of one lobe; remembers which were used so unknown names
// are reported instead of silently ignored. A describing reader (describe())
// holds no values: every get() records its declaration and returns the
// default, so running a lobe's from_params() lists its parameters.
class ParamReader {
 public:
  using Map = std::map<std::string, ParamValue>;
  ParamReader(std::string lobe, const Map& params) : lobe_(std::move(lobe)), params_(params) {}

  static ParamReader describe(std::string lobe, std::vector<ParamDoc>* docs) {
    static const Map kNone;
    ParamReader p(std::move(lobe), kNone);
    p.docs_ = docs;
    return p;
  }
  bool describing() const { return docs_ != nullptr; }
  // Records a parameter read outside the typed get()s (describing only).
  void document(std::string_view name, std::string fallback, std::string range, std::string_view help) {
    if (docs_ && !documented_.count(std::string(name))) {
      documented_.insert(std::string(name));
      docs_->push_back({std::string(name), std::move(fallback), std::move(range), std::string(help)});
    }
  }
  static std::string format(float x) { return fmt(x); }

  float get(const param::Number& d) {
    document(d.name, fmt(d.fallback), "[" + fmt(d.lo) + ", " + fmt(d.hi) + "]", d.help);
    return number(std::string(d.name), d.fallback, d.lo, d.hi);
  }
  Spectrum get(const param::Colour& d) {
    document(d.name, fmt(d.fallback), "[" + fmt(d.lo) + ", " + fmt(d.hi) + "] or r,g,b", d.help);
    return spectrum(std::string(d.name), Spectrum(d.fallback), d.lo, d.hi);
  }
  bool get(const param::Switch& d) {
    document(d.name, d.fallback ? "true" : "false", "true|false", d.help);
    return boolean(std::string(d.name), d.fallback);
  }
  int get(const param::Choice& d) {
    document(d.name, std::string(d.fallback), canonical_options(d.options, "|"), d.help);
    const std::string v = text(std::string(d.name), std::string(d.fallback));
    int index = 0;
    for (size_t at = 0; at <= d.options.size(); ++index) {
      const size_t bar = std::min(d.options.find('|', at), d.options.size());
      std::string_view option = d.options.substr(at, bar - at);
      for (size_t a = 0; a <= option.size();) {
        const size_t sp = std::min(option.find(' ', a), option.size());
        if (option.substr(a, sp - a) == v) return index;
        a = sp + 1;
      }
      at = bar + 1;
    }
    fail(std::string(d.name), "must be " + canonical_options(d.options, " or ") + ", got '" + v + "'");
  }
  std::string get(const param::Text& d) {
    document(d.name, "-", "a name", d.help);
    return text(std::string(d.name), "");
  }
  const ParamValue* get(const param::Numbers& d) {
    document(d.name, "-", "numbers", d.help);
    return raw(std::string(d.name));
  }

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
    for (float x : n) {
      if (!s.empty()) s += ',';
      s += fmt(x);
    }
    return s;
  }
  static std::string fmt(float x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", double(x));
    return buf;
  }
  // "a|b alias|c" -> "a<sep>b<sep>c" (the last separator " or " reads "a, b or c").
  static std::string canonical_options(std::string_view options, std::string_view sep) {
    std::vector<std::string> names;
    for (size_t at = 0; at <= options.size();) {
      const size_t bar = std::min(options.find('|', at), options.size());
      const std::string_view option = options.substr(at, bar - at);
      names.emplace_back(option.substr(0, std::min(option.find(' '), option.size())));
      at = bar + 1;
    }
    std::string out;
    for (size_t i = 0; i < names.size(); ++i) {
      if (i > 0) out += (sep == " or " && i + 1 < names.size()) ? ", " : std::string(sep);
      out += names[i];
    }
    return out;
  }
  std::string lobe_;
  const Map& params_;
  std::set<std::string> used_;
  std::vector<ParamDoc>* docs_ = nullptr;
  std::set<std::string> documented_;
};

}  // namespace odraz
