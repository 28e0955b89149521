// The whole text of a file (test fixtures: generated URDF / MJCF / YAML).
#pragma once

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace poise::test {

inline std::string readFile(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot read " + path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace poise::test
