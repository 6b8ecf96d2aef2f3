// Shared by the fuzz targets: the input written as a file of a private folder (most
// readers take a path), and the rule every reader must follow on any input: return,
// or throw one std::exception whose message names the file (or a file of the folder
// that the input refers to, such as a map's image). Anything else (a crash, an
// exception of another type, std::bad_alloc, a message naming no file) aborts, so
// libFuzzer records the input.
#pragma once

#include <stdlib.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <new>
#include <stdexcept>
#include <string>

namespace strnav::fuzz {

/// The process's scratch folder ($TMPDIR or /tmp, removed at exit). Its configs/ and
/// maps/ link to the repository's data/configs and data/maps, so that the files a seed
/// scenario names (../configs/vehicle.yaml beside scenarios/) are found.
inline const std::string& Folder() {
  static const std::string dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp != nullptr ? tmp : "/tmp") + "/strnav_fuzz_XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) {
      std::perror("mkdtemp");
      std::abort();
    }
    static const std::string kept = pattern;
    std::atexit([] { std::filesystem::remove_all(kept); });
    for (const char* linked : {"configs", "maps"}) {
      std::filesystem::create_directory_symlink(
          std::filesystem::path(STRNAV_SOURCE_DIR) / "data" / linked,
          std::filesystem::path(pattern) / linked);
    }
    return pattern;
  }();
  return dir;
}

/// Writes `size` bytes to Folder()/name (its folder made if need be) and returns the path.
inline std::string WriteFile(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = Folder() + "/" + name;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out.flush()) {
    std::perror(path.c_str());
    std::abort();
  }
  return path;
}

[[noreturn]] inline void Finding(const std::string& what) {
  std::fprintf(stderr, "strnav fuzz finding: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

/// Runs `read()`; a thrown std::exception is accepted when its message names `path`
/// (the file name is enough) or another file of Folder(), and it is not an allocation
/// failure.
template <typename F>
void ExpectCleanOutcome(const std::string& path, F&& read) {
  try {
    read();
  } catch (const std::bad_alloc& e) {
    Finding(std::string("std::bad_alloc: ") + e.what());
  } catch (const std::length_error& e) {
    Finding(std::string("std::length_error: ") + e.what());
  } catch (const std::exception& e) {
    const std::string message = e.what();
    const std::string name = std::filesystem::path(path).filename().string();
    if (message.find(name) == std::string::npos && message.find(Folder()) == std::string::npos) {
      Finding("an error that does not name the file " + name + ": " + message);
    }
  }
}

}  // namespace strnav::fuzz
