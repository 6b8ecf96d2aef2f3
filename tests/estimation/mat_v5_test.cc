// The MAT v5 reader on the Victoria Park files and on broken copies.
#include "strnav/estimation/mat_v5.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "../planning/data_dir.h"
#include "test_files.h"

namespace strnav::estimation {
namespace {

using strnav::testing::ErrorOf;
using strnav::testing::ReadBytes;
using strnav::testing::WriteBytes;

TEST(MatV5, ReadsVictoriaParkDeadReckoning) {
  STRNAV_REQUIRE_DATA(path, "odom_imu/victoria_park/aa3_dr.mat");
  const MatFile f = ReadMatV5(path);
  EXPECT_NE(f.header_text.find("MATLAB 5.0 MAT-file"), std::string::npos);
  for (const char* name : {"speed", "steering", "time"}) {
    const MatMatrix& m = MatVariable(f, name, path);
    EXPECT_EQ(static_cast<size_t>(m.rows) * m.cols, 61945u) << name;
    EXPECT_EQ(std::min(m.rows, m.cols), 1) << name;
  }
  const std::vector<double>& t = MatVariable(f, "time", path).values();
  for (size_t k = 1; k < t.size(); ++k) ASSERT_GE(t[k], t[k - 1]) << k;
  // A truck in a park: speeds of a few m/s, steering within +-1 rad.
  for (double v : MatVariable(f, "speed", path).values()) ASSERT_LT(std::abs(v), 15.0);
  for (double s : MatVariable(f, "steering", path).values()) ASSERT_LT(std::abs(s), 1.0);
  EXPECT_NE(ErrorOf([&] { MatVariable(f, "speeed", path); }).find("no numeric variable 'speeed'"),
            std::string::npos);
}

TEST(MatV5, ReadsVictoriaParkGps) {
  STRNAV_REQUIRE_DATA(path, "odom_imu/victoria_park/aa3_gpsx.mat");
  const MatFile f = ReadMatV5(path);
  for (const char* name : {"Lo_m", "La_m", "timeGps"}) {
    const MatMatrix& m = MatVariable(f, name, path);
    EXPECT_EQ(static_cast<size_t>(m.rows) * m.cols, 4466u) << name;
  }
}

TEST(MatV5, BrokenCopiesAreErrors) {
  STRNAV_REQUIRE_DATA(path, "odom_imu/victoria_park/aa3_gpsx.mat");
  const std::string bytes = ReadBytes(path);
  const std::string cut = WriteBytes("cut.mat", bytes.substr(0, bytes.size() - 1000));
  std::string e = ErrorOf([&] { ReadMatV5(cut); });
  EXPECT_NE(e.find(cut + ": byte "), std::string::npos) << e;
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;

  std::string compressed = bytes;
  compressed[128] = 15;  // the first element's type: miCOMPRESSED
  const std::string c = WriteBytes("compressed.mat", compressed);
  e = ErrorOf([&] { ReadMatV5(c); });
  EXPECT_NE(e.find("byte 128: variable #1 is compressed"), std::string::npos) << e;

  const std::string not_mat = WriteBytes("not.mat", std::string(200, 'x'));
  EXPECT_NE(ErrorOf([&] { ReadMatV5(not_mat); }).find("not a MAT v5 file"), std::string::npos);
  const std::string tiny = WriteBytes("tiny.mat", "MATLAB");
  EXPECT_NE(ErrorOf([&] { ReadMatV5(tiny); }).find("shorter than"), std::string::npos);
}

// A hand-made big-endian file (byte order "MI") with a 1x2 double matrix and its name
// in the small-element form: the byte-swapped paths of the reader.
TEST(MatV5, BigEndianDoubleMatrix) {
  std::string b(128, ' ');
  b.replace(0, 10, "MATLAB 5.0");
  b[124] = 0x01;
  b[125] = 0x00;
  b[126] = 'M';
  b[127] = 'I';
  auto u32 = [&](std::uint32_t v) {
    for (int k = 3; k >= 0; --k) b.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
  };
  auto f64 = [&](double d) {
    std::uint64_t v;
    std::memcpy(&v, &d, 8);
    for (int k = 7; k >= 0; --k) b.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
  };
  u32(14);
  u32(16 + 16 + 8 + 24);           // flags, dims, name (small), real part
  u32(6), u32(8), u32(6), u32(0);  // array flags: mxDOUBLE_CLASS
  u32(5), u32(8), u32(1), u32(2);  // dimensions 1 x 2
  u32((1u << 16) | 1u);            // small element: name "v" of 1 byte
  b += std::string("v\0\0\0", 4);
  u32(9), u32(16);
  f64(1.5), f64(-2.25);
  const MatFile f = ReadMatV5(WriteBytes("be.mat", b));
  const MatMatrix& m = f.matrices.at("v");
  EXPECT_EQ(m.rows, 1);
  EXPECT_EQ(m.cols, 2);
  EXPECT_DOUBLE_EQ(m(0, 0), 1.5);
  EXPECT_DOUBLE_EQ(m(0, 1), -2.25);
}

// A little-endian file of one double matrix "v": dimensions given as doubles (miDOUBLE)
// and the name element's first word as given (a small element: byte count << 16 | type).
std::string OneMatrixFile(double rows, double cols, std::uint32_t name_word) {
  std::string b(128, ' ');
  b.replace(0, 10, "MATLAB 5.0");
  b.replace(124, 4, std::string("\x00\x01IM", 4));
  auto put = [&](const void* p, size_t n) { b.append(static_cast<const char*>(p), n); };
  auto u32 = [&](std::uint32_t v) { put(&v, 4); };
  auto f64 = [&](double v) { put(&v, 8); };
  u32(14), u32(16 + 24 + 8 + 24);  // flags, dims (two doubles), name (small), real part
  u32(6), u32(8), u32(6), u32(0);  // array flags: mxDOUBLE_CLASS
  u32(9), u32(16), f64(rows), f64(cols);
  u32(name_word);
  b += std::string("v\0\0\0", 4);
  u32(9), u32(16), f64(1.5), f64(-2.25);
  return b;
}

// The mat fuzz target's findings: a small data element claiming more than its 4 bytes
// was read past the end of the file (a heap-buffer-overflow), and a dimension beyond int
// was converted to int (undefined behaviour). Both are errors naming the byte.
TEST(MatV5, SmallElementsAndDimensionsOutOfRange) {
  const std::string good = WriteBytes("one.mat", OneMatrixFile(1, 2, (1u << 16) | 1u));
  EXPECT_EQ(ReadMatV5(good).matrices.at("v").cols, 2);
  const std::string big_name = WriteBytes("name.mat", OneMatrixFile(1, 2, (200u << 16) | 1u));
  EXPECT_EQ(
      ErrorOf([&] { ReadMatV5(big_name); }),
      big_name + ": byte 176: variable #1 name: a small data element of 200 bytes (at most 4)");
  for (const double bad : {1e10, -1.0, 0.5, std::nan("")}) {
    const std::string dims = WriteBytes("dims.mat", OneMatrixFile(1, bad, (1u << 16) | 1u));
    const std::string e = ErrorOf([&] { ReadMatV5(dims); });
    EXPECT_NE(e.find(dims + ": byte 160: variable 'v': dimension "), std::string::npos) << e;
    EXPECT_NE(e.find(" is not an integer within [0, 2^31 - 1]"), std::string::npos) << e;
  }
}

}  // namespace
}  // namespace strnav::estimation
