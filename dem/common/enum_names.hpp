// Closed sets as enums with one name table each (input files, outputs, error messages): a table is a
// constexpr std::array of {name, value} pairs in the order the names are listed, and these three
// functions are the only code that walks one.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace common {

template <class E, std::size_t N>
using NameTable = std::array<std::pair<std::string_view, E>, N>;

// The name of e ("?" if the table lacks it).
template <class E, std::size_t N>
constexpr std::string_view name_of(const NameTable<E, N>& table, E e) {
  for (const auto& [name, v] : table)
    if (v == e) return name;
  return "?";
}

// The value named s, if any.
template <class E, std::size_t N>
constexpr std::optional<E> value_named(const NameTable<E, N>& table, std::string_view s) {
  for (const auto& [name, v] : table)
    if (name == s) return v;
  return std::nullopt;
}

// "a, b, c": the names in table order, for error messages.
template <class E, std::size_t N>
std::string name_list(const NameTable<E, N>& table) {
  std::string o;
  for (const auto& [name, v] : table) o += (o.empty() ? "" : ", ") + std::string(name);
  return o;
}

}  // namespace common
