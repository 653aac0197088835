// The names of an enum's values, written once beside the enum and shared by the command line
// (CLI11 transformers) and the scene parser, so the two cannot drift apart.
#pragma once

#include <array>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace skelmorph::io {

template <class E>
struct EnumName {
  E value;
  const char* name;
};
/// One entry per value, in the order they are listed in help texts and messages.
template <class E, std::size_t N>
using NameTable = std::array<EnumName<E>, N>;

/// The name of `value` ("" when the table lacks it).
template <class E, std::size_t N>
const char* nameOf(const NameTable<E, N>& table, E value) {
  for (const auto& e : table)
    if (e.value == value) return e.name;
  return "";
}

/// The value named `name` (exact match), or none.
template <class E, std::size_t N>
std::optional<E> valueOf(const NameTable<E, N>& table, std::string_view name) {
  for (const auto& e : table)
    if (name == e.name) return e.value;
  return std::nullopt;
}

/// name -> value, the form CLI11's CheckedTransformer takes.
template <class E, std::size_t N>
std::map<std::string, E> nameMap(const NameTable<E, N>& table) {
  std::map<std::string, E> out;
  for (const auto& e : table)
    out.emplace(e.name, e.value);
  return out;
}

}  // namespace skelmorph::io