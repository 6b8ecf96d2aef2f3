#include "output.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "strnav/common/atomic_file.h"

namespace strnav::app {

void WriteJsonAtomic(const std::string& path, const nlohmann::json& j) {
  WriteFileAtomic(path, j.dump(2) + "\n");
}

const std::string& DataDir() {
  static const std::string dir = [] {
    const char* env = std::getenv("STRNAV_DATA_DIR");
    if (env != nullptr && *env != '\0') return std::string(env);
    std::error_code ec;
    const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec) return std::string("share/strnav");  // relative to the working directory
    return (self.parent_path().parent_path() / "share" / "strnav").lexically_normal().string();
  }();
  return dir;
}

std::string DataFile(const std::string& relative) {
  return (std::filesystem::path(DataDir()) / relative).string();
}

std::string SharedDataDir(const std::string& given, const std::string& option) {
  const std::string data = given.empty() ? DataDir() : given;
  if (!std::filesystem::is_directory(data)) {
    throw InputError(option + ": " + data +
                     " is not a directory (the data folder: set --data or STRNAV_DATA_DIR)");
  }
  return data;
}

CLI::Validator Within(double lo, double hi, const std::string& unit) {
  const std::string range = "[" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) +
                            "]" + (unit.empty() ? "" : " " + unit);
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || text.find_first_of("xXpP") != std::string::npos) {
          return "'" + text + "' is not a decimal number";
        }
        if (!std::isfinite(v) || v < lo || v > hi) return text + " is not within " + range;
        return "";
      },
      range);
}

CLI::Validator Seed() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const bool digits = !text.empty() && text.size() <= 20 &&
                            text.find_first_not_of("0123456789") == std::string::npos;
        // 20 digits may exceed 2^64 - 1 = 18446744073709551615 (compared as text).
        if (!digits || (text.size() == 20 && text > "18446744073709551615")) {
          return "'" + text + "' is not a seed (a whole number in [0, 18446744073709551615])";
        }
        return "";
      },
      "SEED");
}

int ThreadsOrCores(int threads) {
  return threads > 0 ? threads
                     : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void MakeOutputDir(const std::string& dir, const std::string& option) {
  namespace fs = std::filesystem;
  if (dir.empty()) throw InputError(option + ": an empty path");
  std::error_code ec;
  const fs::path path = fs::absolute(dir, ec);
  if (fs::is_directory(path, ec)) return;
  if (fs::exists(path, ec)) throw InputError(option + " " + dir + ": exists and is not a folder");
  const fs::path parent = path.parent_path();
  if (!fs::is_directory(parent, ec)) {
    throw InputError(option + " " + dir + ": its parent folder " + parent.string() +
                     " does not exist (make it first)");
  }
  if (!fs::create_directory(path, ec) && !fs::is_directory(path)) {
    throw InputError(option + " " + dir + ": cannot make the folder: " + ec.message());
  }
}

}  // namespace strnav::app
