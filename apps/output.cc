#include "output.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "strnav/common/atomic_file.h"

namespace strnav::app {

void WriteJsonAtomic(const std::string& path, const nlohmann::json& j) {
  WriteFileAtomic(path, j.dump(2) + "\n");
}

std::string SharedDataDir(const std::string& given, const std::string& option) {
  std::string data = given;
  if (data.empty()) {
    const char* env = std::getenv("STRNAV_DATA_DIR");
    data = env != nullptr && *env != '\0' ? std::string(env) : SourceFile("../shared/data");
  }
  if (!std::filesystem::is_directory(data)) {
    throw InputError(option + ": " + data + " is not a directory (the shared data folder)");
  }
  return data;
}

int ThreadsOrCores(int threads) {
  return threads > 0 ? threads
                     : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

}  // namespace strnav::app
