// A configuration's validate() refuses it with a message naming `text` (a field, a value).
#pragma once

#include <stdexcept>
#include <string>

namespace poise::test {

template <class Config>
bool validateThrowsNaming(const Config& c, const std::string& text) {
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    return std::string(e.what()).find(text) != std::string::npos;
  }
  return false;
}

}  // namespace poise::test
