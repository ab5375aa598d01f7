// odraz/enum_names.h: the names of an enum's values, written once in a
// table; its name(), parse() and choices() replace hand-written to_string /
// parse pairs and the choice lists of the command line's help.
//   inline constexpr EnumNames<Filter, 2> kFilterNames{{{{Filter::Box, "box"}, {Filter::Gaussian, "gaussian"}}}};
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace odraz {

template <class E, size_t N>
struct EnumNames {
  std::array<std::pair<E, const char*>, N> entries;

  // The value's name; "?" for a value outside the table (a cast integer).
  constexpr const char* name(E e) const {
    for (const auto& [v, n] : entries)
      if (v == e) return n;
    return "?";
  }
  constexpr std::optional<E> parse(std::string_view s) const {
    for (const auto& [v, n] : entries)
      if (s == n) return v;
    return std::nullopt;
  }
  // "a|b|c" in table order, or with other separators: choices(", ", " or ")
  // gives "a, b or c".
  std::string choices(std::string_view sep = "|", std::string_view last_sep = {}) const {
    std::string out;
    for (size_t i = 0; i < N; ++i) {
      if (i > 0) out += (i + 1 == N && !last_sep.empty()) ? last_sep : sep;
      out += entries[i].second;
    }
    return out;
  }
  // "must be a, b or c, got 'x'": the refusal of a name not in the table.
  std::string refusal(std::string_view got) const {
    return "must be " + choices(", ", " or ") + ", got '" + std::string(got) + "'";
  }
};

}  // namespace odraz
