// Atomic result files: complete or absent, never through a planted link, and no
// temporary left behind after an error or a signal.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "strnav/common/atomic_file.h"
#include "temp_files.h"

namespace strnav {
namespace {

namespace fs = std::filesystem;
using testing::TempFilesBeside;

fs::path Scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("strnav_atomic_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(AtomicFile, WritesTheBytesAndLeavesNoTemporary) {
  const fs::path p = Scratch("out.json");
  WriteFileAtomic(p.string(), "first");
  WriteFileAtomic(p.string(), "second, longer");
  EXPECT_EQ(Read(p), "second, longer");
  EXPECT_EQ(TempFilesBeside(p), 0);
  // The usual permissions (0666 minus the umask), not mkstemp's 0600.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  EXPECT_EQ(static_cast<mode_t>(fs::status(p).permissions()) & 0777, 0666 & ~mask);
}

// A link planted where the old writer put its temporary (out.tmp -> victim) is neither
// followed nor removed: the victim keeps its bytes.
TEST(AtomicFile, APlantedLinkIsNotFollowed) {
  const fs::path victim = Scratch("victim.txt");
  std::ofstream(victim) << "precious";
  const fs::path p = Scratch("planted.json");
  fs::remove(p.string() + ".tmp");
  fs::create_symlink(victim, p.string() + ".tmp");
  WriteFileAtomic(p.string(), "result");
  EXPECT_EQ(Read(victim), "precious");
  EXPECT_EQ(Read(p), "result");
  EXPECT_TRUE(fs::is_symlink(p.string() + ".tmp"));
  fs::remove(p.string() + ".tmp");
}

TEST(AtomicFile, AFailureNamesThePathAndLeavesNothing) {
  const fs::path dir = Scratch("a_file");
  std::ofstream(dir) << "x";  // a file where a folder is needed
  const fs::path p = dir / "out.json";
  try {
    WriteFileAtomic(p.string(), "never");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(p));
}

TEST(TempFile, RemovedUnlessCommitted) {
  const fs::path p = Scratch("bag.bag");
  fs::remove(p);
  std::string tmp;
  {
    TempFile t(p.string());
    tmp = t.Path();
    EXPECT_TRUE(fs::exists(tmp));
    EXPECT_EQ(TempFilesBeside(p), 1);
  }
  EXPECT_FALSE(fs::exists(tmp));
  EXPECT_FALSE(fs::exists(p));
  {
    TempFile t(p.string());
    std::ofstream(t.Path()) << "data";
    t.Commit();
  }
  EXPECT_EQ(Read(p), "data");
  EXPECT_EQ(TempFilesBeside(p), 0);
}

// A process killed by SIGTERM, SIGINT (Ctrl-C) or SIGHUP (its terminal closed) while it
// writes removes its temporaries and still dies of the signal.
TEST(TempFile, ASignalRemovesTheTemporaries) {
  for (const int sig : {SIGTERM, SIGINT, SIGHUP}) {
    const fs::path p = Scratch("killed.bag");
    fs::remove(p);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      InstallTempFileCleanup();
      TempFile t(p.string());
      std::ofstream(t.Path()) << "half";
      std::raise(sig);
      ::_exit(0);  // not reached
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    EXPECT_TRUE(WIFSIGNALED(status)) << sig;
    EXPECT_EQ(WTERMSIG(status), sig);
    EXPECT_EQ(TempFilesBeside(p), 0) << sig;
    EXPECT_FALSE(fs::exists(p)) << sig;
  }
}

}  // namespace
}  // namespace strnav
