// The text of data files: plain or bzip2, never from something that is not a file.
#include "strnav/common/text_lines.h"

#include <bzlib.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace strnav::text {
namespace {

namespace fs = std::filesystem;

std::string ErrorOf(const std::string& path, size_t max_bytes = kMaxTextBytes) {
  try {
    (void)ReadFileText(path, max_bytes);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

// `text` as one bzip2 stream.
std::string Bzip2(const std::string& text) {
  std::string out(text.size() + text.size() / 100 + 1000, '\0');
  unsigned size = static_cast<unsigned>(out.size());
  const int rc = BZ2_bzBuffToBuffCompress(out.data(), &size, const_cast<char*>(text.data()),
                                          static_cast<unsigned>(text.size()), 9, 0, 0);
  EXPECT_EQ(rc, BZ_OK);
  out.resize(size);
  return out;
}

// A temporary folder of its own, removed at the end.
struct Scratch {
  fs::path dir = fs::temp_directory_path() / ("strnav_text_" + std::to_string(::getpid()));
  Scratch() { fs::create_directories(dir); }
  ~Scratch() { fs::remove_all(dir); }
  std::string Write(const std::string& name, const std::string& bytes) const {
    std::ofstream(dir / name, std::ios::binary) << bytes;
    return (dir / name).string();
  }
};

TEST(TextLines, PlainFilesAndThingsThatAreNotFiles) {
  const Scratch scratch;
  const fs::path& d = scratch.dir;
  std::ofstream(d / "a.txt") << "ODOM 1 2 3\n";
  EXPECT_EQ(ReadFileText((d / "a.txt").string()), "ODOM 1 2 3\n");
  // A log that is a link to /dev/zero would be read forever.
  fs::remove(d / "zero.clf");
  fs::create_symlink("/dev/zero", d / "zero.clf");
  EXPECT_NE(ErrorOf((d / "zero.clf").string()).find("not a regular file"), std::string::npos);
  EXPECT_NE(ErrorOf(d.string()).find("not a regular file"), std::string::npos);
  EXPECT_NE(ErrorOf((d / "none.clf").string()).find("cannot open"), std::string::npos);
  // A file above the cap is refused before it is read.
  const std::string big = scratch.Write("big.txt", std::string(2000, 'x'));
  EXPECT_EQ(ErrorOf(big, 1999), big + ": larger than 1999 bytes");
  EXPECT_EQ(ReadFileBytes(big, 2000).size(), 2000u);
}

// Concatenated bzip2 streams (pbzip2, `cat a.bz2 b.bz2`) read as one text; a bomb (a small
// file that decompresses past the cap: 3 streams of 1 MiB of one letter, about 150 bytes
// each) is refused as it unpacks, with the cap in the message; a stream cut short or
// corrupt is an error.
TEST(TextLines, Bzip2StreamsAndBombs) {
  const Scratch scratch;
  const std::string a(1 << 20, 'a'), b = "ODOM 1 2 3\n";
  const std::string two = scratch.Write("two.clf.bz2", Bzip2(a) + Bzip2(b));
  EXPECT_EQ(ReadFileText(two), a + b);
  const std::string one_stream = Bzip2(a);
  ASSERT_LT(one_stream.size(), 1000u);
  const std::string bomb = scratch.Write("bomb.clf.bz2", one_stream + one_stream + one_stream);
  EXPECT_EQ(ReadFileText(bomb, 3 << 20).size(), size_t{3} << 20);
  EXPECT_EQ(ErrorOf(bomb, (3 << 20) - 1), bomb + ": decompresses to more than " +
                                              std::to_string((3 << 20) - 1) +
                                              " bytes (a bzip2 bomb?)");
  EXPECT_EQ(ErrorOf(bomb, 2 << 20), bomb + ": decompresses to more than 2 MiB (a bzip2 bomb?)");
  const std::string cut = scratch.Write("cut.clf.bz2", one_stream.substr(0, one_stream.size() / 2));
  EXPECT_NE(ErrorOf(cut).find("truncated bzip2 stream"), std::string::npos) << ErrorOf(cut);
  std::string broken = Bzip2(std::string(100000, 'q') + b + a.substr(0, 5000));
  broken[broken.size() / 2] ^= 0x55;
  const std::string bad = scratch.Write("bad.clf.bz2", broken);
  EXPECT_NE(ErrorOf(bad).find("corrupt bzip2 data"), std::string::npos) << ErrorOf(bad);
}

TEST(TextLines, SizesInMessages) {
  EXPECT_EQ(SizeText(kMaxTextBytes), "512 MiB");
  EXPECT_EQ(SizeText(size_t{2} << 30), "2 GiB");
  EXPECT_EQ(SizeText(1000), "1000 bytes");
  EXPECT_EQ(SizeText((size_t{1} << 20) + 1), "1048577 bytes");
}

}  // namespace
}  // namespace strnav::text
