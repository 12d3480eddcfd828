// A decimal number that is the whole of a piece of text (a command-line value, a list item):
// nothing when the text is empty, not a number, or has anything after the number.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>

namespace drumseg::fields {

inline std::optional<double> whole_number(const std::string& text) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used == 0 || used != text.size()) return std::nullopt;
  return v;
}

}  // namespace drumseg::fields
