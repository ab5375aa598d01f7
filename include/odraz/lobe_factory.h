// odraz/lobe_factory.h: every lobe of the library by name, with its
// parameters, as a run-time value (std::variant). The names are the same on
// the command line (`odraz bsdf NAME --param v`), in scene files
// (ODRAZ_materials_bsdf {"lobe": NAME, "param": v}) and in docs/lobes/.
//
// The registry is one type list, LibraryLobes: each lobe declares in its own
// header its `name` (and optionally an `alias`), a one-line `summary` and
// `static L from_params(ParamReader&)`, which reads its parameters through
// their declarations (odraz/params.h: name, default, range, help) and so is
// also its parameter list. The variant, the names, make_lobe and lobe_help
// below, and the renderer's component variant (render/material.h), are all
// generated from the list: adding a lobe is one header and one entry here.
#pragma once

#include <string>
#include <tuple>
#include <string_view>
#include <variant>
#include <vector>

#include "odraz/lobes/clearcoat.h"
#include "odraz/lobes/coated_diffuse.h"
#include "odraz/lobes/conductor.h"
#include "odraz/lobes/dielectric.h"
#include "odraz/lobes/diffuse_transmission.h"
#include "odraz/lobes/iridescent.h"
#include "odraz/lobes/lafortune.h"
#include "odraz/lobes/lambert.h"
#include "odraz/lobes/layered.h"
#include "odraz/lobes/measured.h"
#include "odraz/lobes/mirror.h"
#include "odraz/lobes/modified_phong.h"
#include "odraz/lobes/phong.h"
#include "odraz/lobes/rough_dielectric.h"
#include "odraz/lobes/sheen.h"
#include "odraz/lobes/torrance_sparrow.h"
#include "odraz/lobes/ward.h"
#include "odraz/params.h"

namespace odraz {

// The layered lobes of the KHR material extensions, over a Lambert base of
// albedo rho (odraz/lobes/layered.h): what `odraz bsdf clearcoat` and
// `odraz bsdf sheen` check. The renderer layers the same tops over the whole
// glTF material (render/material.h).
using ClearcoatOverLambert = Layered<Clearcoat, Lambert>;
using SheenOverLambert = Layered<Sheen, Lambert>;

// A list of lobe types; `variant` is std::variant of them.
template <class... L>
struct LobeList {
  using variant = std::variant<L...>;
  static constexpr size_t size = sizeof...(L);
};

// What a registered lobe declares (see the header comment).
template <class L>
concept RegisteredLobe = requires(ParamReader& p) {
  { L::name } -> std::convertible_to<std::string_view>;
  { L::summary } -> std::convertible_to<std::string_view>;
  { L::from_params(p) } -> std::same_as<L>;
};

// THE registry: every lobe `odraz bsdf`, ODRAZ_materials_bsdf and the
// renderer know by name, in the order `odraz bsdf --help` lists them.
using LibraryLobes = LobeList<Lambert, Mirror, Dielectric, Conductor, Phong, ModifiedPhong, TorranceSparrow, Ward,
                              Lafortune, RoughDielectric, CoatedDiffuse, ClearcoatOverLambert, SheenOverLambert,
                              DiffuseTransmission, Iridescent>;

using AnyLobe = LibraryLobes::variant;

namespace detail {
template <class List>
struct Registry;
template <class... L>
struct Registry<LobeList<L...>> {
  static_assert((RegisteredLobe<L> && ...), "every registered lobe declares name, summary and from_params");
  static std::vector<std::string> names() { return {std::string(L::name)...}; }
  // Builds the lobe whose name (or alias) is `n`; false when none is.
  template <class Variant>
  static bool make(std::string_view n, ParamReader& p, Variant* out) {
    auto try_one = [&]<class T>() {
      bool match = n == T::name;
      if constexpr (requires { T::alias; }) match = match || n == T::alias;
      if (match) *out = T::from_params(p);
      return match;
    };
    return (try_one.template operator()<L>() || ...);
  }
};
}  // namespace detail

inline std::vector<std::string> lobe_names() { return detail::Registry<LibraryLobes>::names(); }

// The parameters of lobe L, with their defaults, ranges and help, as its
// from_params() (the measured lobe: read_params()) declares them.
template <class L>
std::vector<ParamDoc> lobe_params_of() {
  std::vector<ParamDoc> docs;
  ParamReader p = ParamReader::describe(std::string(L::name), &docs);
  if constexpr (requires { L::read_params(p); }) (void)L::read_params(p);
  else (void)L::from_params(p);
  return docs;
}

inline std::string describe_flags(BsdfFlags f) {
  std::string s;
  auto add = [&](BsdfFlags bit, const char* name) {
    if (has(f, bit)) s += (s.empty() ? "" : " ") + std::string(name);
  };
  add(BsdfFlags::Diffuse, "diffuse");
  add(BsdfFlags::Glossy, "glossy");
  add(BsdfFlags::Specular, "delta");
  add(BsdfFlags::Reflection, "reflection");
  add(BsdfFlags::Transmission, "transmission");
  add(BsdfFlags::NonPhysical, "[non-physical]");
  return s.empty() ? "black (no scattering)" : s;
}

// Relative IOR of a transmissive lobe (1 for reflection-only lobes), used by
// the generalised reciprocity check.
inline float lobe_eta(const AnyLobe& lobe) {
  return std::visit([](const auto& l) -> float {
    if constexpr (requires { l.eta; }) return float(l.eta);
    else return 1.0f;
  }, lobe);
}

// The parameters of the `measured` lobe (odraz/lobes/measured.h), which
// make_lobe cannot build: the caller reads the file and sets Measured::table.
using MeasuredParams = Measured::Params;
inline MeasuredParams measured_params(const ParamReader::Map& params) {
  ParamReader p(std::string(Measured::name), params);
  return Measured::read_params(p);
}

// Throws ParamError with one clear sentence for an unknown lobe, an unknown
// parameter or a value out of range (each lobe's check()).
inline AnyLobe make_lobe(std::string_view name, const ParamReader::Map& params) {
  const std::string n(name);
  ParamReader p(n, params);
  AnyLobe out;
  if (!detail::Registry<LibraryLobes>::make(n, p, &out)) {
    std::string known;
    for (const auto& k : lobe_names()) known += (known.empty() ? "" : ", ") + k;
    throw ParamError("unknown lobe '" + n + "' (known: " + known + ")");
  }
  p.finish();
  const std::string problem = std::visit([](const auto& l) { return l.check(); }, out);
  if (!problem.empty()) throw ParamError(problem);
  return out;
}

// Every lobe, its summary and its parameters (default, range, help), as
// `odraz bsdf --help` prints them.
inline std::string lobe_help() {
  std::string out;
  auto one = [&]<class L>() {
    std::string title = "  " + std::string(L::name);
    if constexpr (requires { L::alias; }) title += " (or " + std::string(L::alias) + ")";
    out += title + ": " + std::string(L::summary) + "\n";
    auto pad = [](std::string t, size_t w) { return t.size() < w ? t + std::string(w - t.size(), ' ') : t + ' '; };
    for (const ParamDoc& d : lobe_params_of<L>())
      out += "      " + pad(d.name, 14) + d.fallback + "  " + d.range + "  " + d.help + "\n";
  };
  [&]<class... L>(LobeList<L...>*) { (one.template operator()<L>(), ...); }(static_cast<LibraryLobes*>(nullptr));
  one.template operator()<Measured>();  // data, not in the variant: make_lobe cannot build it
  return out;
}

}  // namespace odraz
