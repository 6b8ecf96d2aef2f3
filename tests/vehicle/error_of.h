// Test helper: write `text` to a scratch file, run a loader on it, return the error.
#pragma once

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace strnav::test {

/// The message of the std::runtime_error `load(path)` throws for a file holding
/// `text` (named `name` in the temp folder), or "" when it does not throw.
template <typename Load>
std::string ErrorOf(const std::string& text, const std::string& name, Load load) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  try {
    load(p.string());
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace strnav::test
