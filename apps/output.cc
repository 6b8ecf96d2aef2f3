#include "output.h"

#include "strnav/optimization/atomic_file.h"

namespace strnav::app {

void WriteJsonAtomic(const std::string& path, const nlohmann::json& j) {
  WriteFileAtomic(path, j.dump(2) + "\n");
}

}  // namespace strnav::app
