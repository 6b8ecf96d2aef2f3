#include "strnav/common/yaml_reader.h"

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace strnav::yaml {
namespace {

// The message of what `f` throws ("" when it does not).
template <typename F>
std::string ErrorOf(F f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

std::string Write(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}

TEST(YamlReader, MapReaderReadsAndRejectsUnknownKeysAndWrongTypes) {
  const std::string f = Write("strnav_yaml_reader.yaml",
                              "a: 1.5\nn: 3\nflag: true\nmode: fast\nv: [1, 2]\nsub: {x: 2}\n");
  MapReader r(f, LoadFile(f));
  EXPECT_EQ(r.Number("a", 0.0), 1.5);
  EXPECT_EQ(r.Integer("n", 0, 0, 10), 3);
  EXPECT_TRUE(r.Bool("flag", false));
  EXPECT_EQ(r.String("mode", "", {"fast", "slow"}), "fast");
  EXPECT_EQ(r.Numbers("v", {}, 2), (std::vector<double>{1, 2}));
  EXPECT_EQ(r.Number("missing", 7.0), 7.0);
  MapReader sub(f, r.Node("sub"), "sub.");
  EXPECT_EQ(sub.Number("x", 0.0), 2.0);
  sub.Finish();
  r.Finish();
  // An unknown key, with its line, and one nested (the context names it).
  const std::string g = Write("strnav_yaml_reader_bad.yaml", "a: 1\nb: 2\nsub: {x: 1, y: 2}\n");
  MapReader bad(g, LoadFile(g));
  bad.Number("a", 0.0);
  bad.Node("sub");
  EXPECT_EQ(ErrorOf([&] { bad.Finish(); }), g + ":2: b: unknown key");
  MapReader bad_sub(g, LoadFile(g)["sub"], "sub.");
  bad_sub.Number("x", 0.0);
  EXPECT_EQ(ErrorOf([&] { bad_sub.Finish(); }), g + ":3: sub.y: unknown key");
  // Wrong types and values.
  const std::string h = Write("strnav_yaml_reader_types.yaml",
                              "a: abc\nflag: maybe\nv: [1, x]\nn: 2.5\nmode: odd\nk: .nan\n");
  MapReader t(h, LoadFile(h));
  EXPECT_EQ(ErrorOf([&] { t.Number("a", 0.0); }), h + ":1: a: needs a number, got 'abc'");
  EXPECT_EQ(ErrorOf([&] { t.Bool("flag", false); }), h + ":2: flag: needs true or false");
  EXPECT_EQ(ErrorOf([&] { t.Numbers("v", {}); }), h + ":3: v: needs numbers only");
  EXPECT_EQ(ErrorOf([&] { t.Integer("n", 0, 0, 5); }), h + ":4: n: must be an integer");
  EXPECT_EQ(ErrorOf([&] {
              t.String("mode", "", {"fast", "slow"});
            }),
            h + ":5: mode: 'odd' is not one of fast|slow");
  EXPECT_EQ(ErrorOf([&] { t.Number("k", 0.0); }), h + ":6: k: must be finite, got .nan");
  // Ranges in messages: the side that is violated, in short numbers (std::to_string
  // printed the largest double as a bound in 309 digits).
  const std::string q = Write("strnav_yaml_reader_range.yaml", "big: 1e300\nneg: -2\nmid: 7\n");
  MapReader u(q, LoadFile(q));
  EXPECT_EQ(ErrorOf([&] { u.Positive("big", 1.0, 1e6); }), q + ":1: big: 1e+300 is not <= 1e+06");
  EXPECT_EQ(ErrorOf([&] { u.Positive("neg", 1.0); }), q + ":2: neg: must be > 0, got -2");
  EXPECT_EQ(ErrorOf([&] { u.Number("mid", 0.0, 0.25, 5.5); }), q + ":3: mid: 7 is not <= 5.5");
}

// yaml-cpp keeps the first of two equal keys silently; strnav's readers refuse them.
TEST(YamlReader, AKeyGivenTwiceIsAnError) {
  const std::string p = (std::filesystem::temp_directory_path() / "strnav_dup.yaml").string();
  std::ofstream(p) << "a: 1\nb:\n  c: 2\n  d: 3\n  c: 4\n";
  try {
    (void)LoadFile(p);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p + ":5: c: duplicate key"), std::string::npos)
        << e.what();
  }
  std::ofstream(p) << "a: 1\nb: [ {x: 1}, {x: 2, x: 3} ]\n";
  EXPECT_THROW((void)LoadFile(p), std::runtime_error);
  std::ofstream(p) << "a: 1\nb: {x: 1}\nc: [1, 1]\n";  // equal values, distinct keys
  EXPECT_NO_THROW((void)LoadFile(p));
}

TEST(YamlReader, PiecesForReadersWithTheirOwnMessages) {
  EXPECT_EQ(ErrorOf([] { LoadFile("/nonexistent/strnav.yaml"); }),
            "/nonexistent/strnav.yaml: cannot open");
  const std::string s = Write("strnav_yaml_reader_syntax.yaml", "a: 1\nb: [1\n");
  EXPECT_EQ(ErrorOf([&] { LoadFile(s); }).rfind(s + ":", 0), 0u);  // "FILE:LINE: ..."
  const YAML::Node n = YAML::Load("x: 2\ny: abc\nz: [1]\nw: 3\n");
  EXPECT_EQ(Convert<double>(n["x"]), 2.0);
  std::string why;
  EXPECT_FALSE(Convert<double>(n["y"], &why));
  EXPECT_EQ(why, "bad conversion");
  EXPECT_FALSE(Convert<double>(n["z"]));
  EXPECT_FALSE(Convert<double>(n["missing"]));
  EXPECT_EQ(Shown(n["y"]), "abc");
  EXPECT_EQ(Shown(n["z"]), "(not a scalar)");
  const auto unknown = UnknownKey(n, [](const std::string& k) { return k != "z" && k != "w"; });
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->Scalar(), "z");  // the first in file order
  EXPECT_EQ(unknown->Mark().line, 2);
  EXPECT_FALSE(UnknownKey(n, [](const std::string&) { return true; }));
  EXPECT_FALSE(UnknownKey(YAML::Load("[1, 2]"), [](const std::string&) { return false; }));
  // Found by the tune_space_yaml fuzzer: keys that are not scalars ("? 8  : " and "[a]: 1")
  // are unknown; they used to escape as yaml-cpp's bare "bad conversion", naming no file.
  for (const char* text : {"? 8  : ", "[a]: 1", "{b: 2}: 3"}) {
    const auto k = UnknownKey(YAML::Load(text), [](const std::string&) { return true; });
    EXPECT_TRUE(k || !YAML::Load(text).IsMap()) << text;
    const std::string f = Write("strnav_yaml_reader_key.yaml", text);
    const std::string e = ErrorOf([&] {
      MapReader r(f, LoadFile(f));
      r.Finish();
    });
    EXPECT_EQ(e.rfind(f + ":1: ", 0), 0u) << text << ": " << e;
    EXPECT_NE(e.find("unknown key"), std::string::npos) << text << ": " << e;
  }
  EXPECT_EQ(Where("f.yaml", n["w"].Mark()), "f.yaml:4");
  EXPECT_EQ(Where("f.yaml", YAML::Mark::null_mark()), "f.yaml");
}

}  // namespace
}  // namespace strnav::yaml
