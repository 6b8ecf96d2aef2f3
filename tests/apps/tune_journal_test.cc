// The tuner's journal reader (apps/tune_journal.cc) on good and bad records, among them
// the inputs the tune_journal fuzz target found.
#include "tune_journal.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace strnav::app {
namespace {

std::string Journal(const std::string& name, const std::string& text) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("strnav_journal_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

// One record with `index` and `seed` as written (JSON text).
std::string Record(const std::string& index, const std::string& seed) {
  return "{\"index\":" + index + ",\"unit\":[0.5],\"values\":[1.5],\"seed\":" + seed +
         ",\"objective\":0.25,\"failed\":false,\"wall_s\":1.5,\"detail\":{\"runs\":6}}\n";
}

std::string ErrorOf(const std::string& path) {
  try {
    ReadEvaluations(path);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

TEST(TuneJournal, ReadsItsRecords) {
  const std::string path =
      Journal("good.jsonl", Record("3", "18446744073709551615") + Record("4", "0"));
  const std::vector<vehicle::tuning::Evaluation> e = ReadEvaluations(path);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].index, 3);
  EXPECT_EQ(e[0].seed, 18446744073709551615ull);
  EXPECT_EQ(e[1].index, 4);
  EXPECT_EQ(e[1].seed, 0u);
  EXPECT_DOUBLE_EQ(e[0].result.value, 0.25);
  EXPECT_EQ(e[0].values, std::vector<double>{1.5});
}

// An index or seed beyond its type, negative or not an integer is an error naming the
// line and the field (1e300 was converted to int: undefined behaviour, UBSan stopped).
TEST(TuneJournal, IntegerFieldsOutOfRangeAreErrorsNamingTheLine) {
  const std::string good = Record("1", "7");
  struct Case {
    const char* index;
    const char* seed;
    const char* message;
  } cases[] = {
      {"1e300", "7", "index 1e+300 is not an integer within [0, 2147483647]"},
      {"2147483648", "7", "index 2147483648 is not an integer within [0, 2147483647]"},
      {"-1", "7", "index -1 is not an integer within [0, 2147483647]"},
      {"2.5", "7", "index 2.5 is not an integer within [0, 2147483647]"},
      {"2", "-1", "seed -1 is not an integer within [0, 18446744073709551615]"},
      {"2", "1e20", "seed 1e+20 is not an integer within [0, 18446744073709551615]"},
  };
  for (const Case& c : cases) {
    // The bad record is not the last line (a bad last line is taken as cut short).
    const std::string path = Journal("bad.jsonl", good + Record(c.index, c.seed) + good);
    EXPECT_EQ(ErrorOf(path), path + ":2: " + c.message);
  }
}

}  // namespace
}  // namespace strnav::app
