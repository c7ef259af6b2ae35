#pragma once
// One table of names per enum, serving both directions: to_string(value) and
// from_string(text) are written once here instead of a switch and a loop per enum.
// The names are interface contracts (CLI, YAML, JSON, HDF5 codes).
#include <array>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace roeopt {

template <class Enum, std::size_t Count>
struct enum_names {
  std::array<std::pair<Enum, const char*>, Count> entries;

  // The name of `value`; the first entry's for a value not in the table (a cast from
  // a corrupt integer), so that a name is always printable.
  const char* name(Enum value) const {
    for (const auto& e : entries)
      if (e.first == value) return e.second;
    return entries.front().second;
  }
  std::optional<Enum> parse(const std::string& text) const {
    for (const auto& e : entries)
      if (text == e.second) return e.first;
    return std::nullopt;
  }
  // parse, or std::invalid_argument("unknown <what> '<text>'").
  Enum parse_or_throw(const std::string& text, const char* what) const {
    if (const auto value = parse(text)) return *value;
    throw std::invalid_argument(std::string("unknown ") + what + " '" + text + "'");
  }
};

template <class Enum, class... Names>
constexpr auto make_enum_names(std::pair<Enum, const char*> first, Names... rest) {
  return enum_names<Enum, 1 + sizeof...(rest)>{{{first, rest...}}};
}

}  // namespace roeopt
