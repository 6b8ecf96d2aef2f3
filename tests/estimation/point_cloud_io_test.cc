// Readers of point_cloud_io.h on the real clouds and on broken copies written here.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include "../planning/data_dir.h"
#include "strnav/estimation/point_cloud_io.h"
#include "test_files.h"

namespace strnav::estimation {
namespace {

using strnav::testing::ErrorOf;
using strnav::testing::ReadBytes;
using strnav::testing::ScratchPath;
using strnav::testing::WriteBytes;

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// A copy of `good` with `from` replaced by `to`, written as `file`, must fail to read
// with a message holding every one of `parts`.
struct Edit {
  const char* file;
  const char* from;
  std::string to;
  std::vector<std::string> parts;
};
template <typename Reader>
void ExpectEditErrors(Reader read, const std::string& good, const std::vector<Edit>& edits) {
  for (const Edit& e : edits) {
    std::string s = good;
    s.replace(s.find(e.from), std::string(e.from).size(), e.to);
    const std::string msg = ErrorOf([&] { read(WriteBytes(e.file, s)); });
    for (const auto& part : e.parts) EXPECT_TRUE(Contains(msg, part)) << e.file << ": " << msg;
  }
}

TEST(PcdReader, FastGicpBinary) {
  STRNAV_REQUIRE_DATA(path, "pointclouds/fast_gicp/251370668.pcd");
  const PointCloud3 c = ReadPcd(path);
  EXPECT_EQ(c.size(), 69088u);
  ASSERT_EQ(c.intensity.size(), c.size());
  size_t removed = 0;
  const PointCloud3 finite = RemoveNonFinitePoints(c, &removed);
  EXPECT_EQ(finite.size() + removed, c.size());
  // A LiDAR scan: points within 150 m of the sensor.
  for (const auto& p : finite.points) ASSERT_LT(p.norm(), 150.0);
}

TEST(PcdReader, BunnyAscii) {
  STRNAV_REQUIRE_DATA(path, "pointclouds/pcl/bun0.pcd");
  const PointCloud3 c = ReadPcd(path);
  ASSERT_EQ(c.size(), 397u);
  EXPECT_TRUE(c.intensity.empty());
  // First data line of the file: 0.0054215998 0.11349 0.040748999 ...
  EXPECT_NEAR(c.points[0].x(), 0.0054215998, 1e-7);
  EXPECT_NEAR(c.points[0].y(), 0.11349, 1e-7);
  EXPECT_NEAR(c.points[0].z(), 0.040748999, 1e-7);
}

TEST(PcdReader, RoundTripEveryEncoding) {
  PointCloud3 c;
  for (int i = 0; i < 500; ++i) {
    c.points.emplace_back(0.01 * i, std::sin(0.1 * i), -2.0 + 0.003 * i);
    c.intensity.push_back(static_cast<float>(i % 17));
  }
  for (const auto enc :
       {PcdEncoding::kAscii, PcdEncoding::kBinary, PcdEncoding::kBinaryCompressed}) {
    const std::string path =
        ScratchPath("roundtrip_" + std::to_string(static_cast<int>(enc)) + ".pcd");
    WritePcd(path, c, enc);
    const PointCloud3 r = ReadPcd(path);
    ASSERT_EQ(r.size(), c.size());
    ASSERT_EQ(r.intensity.size(), c.size());
    for (size_t i = 0; i < c.size(); ++i) {
      ASSERT_LT((r.points[i] - c.points[i]).norm(), 1e-6) << i;
      ASSERT_EQ(r.intensity[i], c.intensity[i]);
    }
  }
  const std::string text = ReadBytes(ScratchPath("roundtrip_2.pcd"));
  EXPECT_TRUE(Contains(text, "DATA binary_compressed"));
}

// An ASCII PCD of two points, the base of the broken copies below.
const char* const kTwoPointPcd =
    "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
    "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n";

TEST(PcdReader, BrokenFilesNameLineAndField) {
  const std::string good = kTwoPointPcd;
  EXPECT_EQ(ReadPcd(WriteBytes("good.pcd", good)).size(), 2u);
  ExpectEditErrors(
      [](const std::string& f) { ReadPcd(f); }, good,
      {{"nofield.pcd", "FIELDS x y z", "FIELDS x y w", {"nofield.pcd:11:", "lacks 'z'"}},
       {"keyword.pcd", "VIEWPOINT", "VIEWPIONT", {"keyword.pcd:9:", "VIEWPIONT"}},
       {"size.pcd", "SIZE 4 4 4", "SIZE 4 4", {"size.pcd:4:"}},
       {"points.pcd", "POINTS 2", "POINTS 3", {"points.pcd:11:", "WIDTH * HEIGHT"}},
       {"data.pcd", "DATA ascii", "DATA binary_lzf", {"data.pcd:11:"}},
       {"type.pcd", "TYPE F F F", "TYPE F U F", {"field 'y'"}},
       {"nosize.pcd", "SIZE 4 4 4\n", "", {"nosize.pcd:10: SIZE missing before DATA"}},
       {"notype.pcd", "TYPE F F F\n", "", {"notype.pcd:10: TYPE missing before DATA"}},
       {"twice.pcd",
        "SIZE 4 4 4\n",
        "SIZE 4 4 4\nFIELDS x y z\n",
        {"twice.pcd:5: FIELDS repeated"}}});
  // ASCII point data is checked line by line: PCL's reader crashed (SEGV, a finding of
  // the pcd fuzz target) on bytes other than numbers in it.
  ExpectEditErrors(
      [](const std::string& f) { ReadPcd(f); }, good,
      {{"word.pcd", "4 5 6", "4 five 6", {"word.pcd:13: value 2 of point 1", "'five'"}},
       {"bytes.pcd",
        "4 5 6",
        std::string("4 5\0\xff 6", 7),
        {"bytes.pcd:13: value 2 of point 1 is not a finite decimal number or nan: '5?\?'"}},
       {"inf.pcd", "1 2 3", "1 inf 3", {"inf.pcd:12: value 2 of point 0", "'inf'"}},
       {"hex.pcd", "1 2 3", "1 0x2 3", {"hex.pcd:12: value 2 of point 0", "'0x2'"}},
       {"short.pcd",
        "1 2 3\n4 5 6",
        "1.000 2.000 3.000\n4 5",
        {"short.pcd:13: point 1 has 2 values, 3 expected"}},
       {"long.pcd", "4 5 6", "4 5 6 7", {"long.pcd:13: point 1 has 4 values, 3 expected"}},
       {"blank.pcd",
        "1 2 3\n4 5 6",
        "1.000 2.000 3.000\n \t",
        {"blank.pcd: ascii point data has 1 point lines, the header declares 2"}},
       {"extra.pcd",
        "4 5 6\n",
        "4 5 6\n7 8 9\n",
        {"extra.pcd:14: more point lines than the 2 points of the header"}},
       {"fewer.pcd",
        "1 2 3\n4 5 6\n",
        "1.000 2.000 3.000\n",
        {"fewer.pcd: ascii point data has 1 point lines, the header declares 2"}}});
  // The header: control bytes (a vertical tab made PCL's reader crash, the pcd fuzz
  // target's finding), fields named twice, a COUNT other than 1 for a coordinate.
  ExpectEditErrors(
      [](const std::string& f) { ReadPcd(f); }, good,
      {{"vtab.pcd", "VERSION 0.7\n", "VERSION 0.7\n\v\n", {"vtab.pcd:3: byte 11 in the header"}},
       {"nul.pcd", "WIDTH 2", std::string("WIDTH\0 2", 9), {"nul.pcd:7: byte 0 in the header"}},
       {"field.pcd", "FIELDS x y z", "FIELDS x y x", {"field.pcd:3: field 'x' repeated"}},
       {"xcount.pcd",
        "COUNT 1 1 1",
        "COUNT 2 1 1",
        {"xcount.pcd:11: field 'x' has COUNT 2 (1 expected)"}},
       {"ftype.pcd", "SIZE 4 4 4", "SIZE 2 4 4", {"ftype.pcd:11: field 'x' has TYPE F and SIZE 2"}},
       {"type.pcd", "TYPE F F F", "TYPE F F G", {"type.pcd:5: TYPE entry 'G' is not F, I or U"}}});
  // Blank lines are skipped, "nan" is an invalid point, CRLF line ends are read.
  const PointCloud3 nan = ReadPcd(
      WriteBytes("nan.pcd", good.substr(0, good.find("1 2 3")) + "\n1 2 3\r\n\nnan nan nan\r\n"));
  ASSERT_EQ(nan.size(), 2u);
  EXPECT_EQ(nan.points[0], Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(std::isnan(nan.points[1].x()));
  // The pcd fuzz target's finding: no SIZE or TYPE, binary data; PCL's reader crashed
  // (SEGV) on fields of no size.
  std::string e = ErrorOf([&] {
    ReadPcd(WriteBytes("sizeless.pcd", "\r\nFIELDS x y z\nWIDTH 4\nHEIGHT 1\nDATA binary\nasst"));
  });
  EXPECT_TRUE(Contains(e, "sizeless.pcd:5: SIZE missing before DATA")) << e;
  e = ErrorOf([&] { ReadPcd(WriteBytes("empty.pcd", "")); });
  EXPECT_TRUE(Contains(e, "no DATA line")) << e;
  e = ErrorOf([&] { ReadPcd(ScratchPath("does_not_exist.pcd")); });
  EXPECT_TRUE(Contains(e, "cannot open")) << e;
}

// Counts beyond what the file holds are refused before anything is multiplied out or
// allocated: the pcd fuzz target's findings (WIDTH 2^63 - 1 x HEIGHT 3 overflowed a
// long, undefined behaviour; 10^8 declared ASCII points made PCL allocate 1.2 GB and run
// for half a minute).
TEST(PcdReader, CountsBeyondTheFileAreRefusedBeforeAllocating) {
  const std::string good = kTwoPointPcd;
  ExpectEditErrors(
      [](const std::string& f) { ReadPcd(f); }, good,
      {{"overflow.pcd",
        "WIDTH 2\nHEIGHT 1",
        "WIDTH 9223372036854775807\nHEIGHT 3",
        {"overflow.pcd:11: WIDTH 9223372036854775807 x HEIGHT 3 points cannot be in the 12 "
         "bytes after the header"}},
       {"many.pcd",
        "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2",
        "WIDTH 100000000\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 100000000",
        {"many.pcd:11: WIDTH 100000000 x HEIGHT 1 points cannot be in the 12 bytes"}},
       {"ascii.pcd",
        "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2",
        "WIDTH 4\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4",
        {"ascii.pcd: ascii point data truncated: 12 bytes for 4 points of 3 values"}},
       {"valuesize.pcd", "SIZE 4 4 4", "SIZE 4 3 4", {"valuesize.pcd:4: SIZE entry '3'"}},
       {"count.pcd", "COUNT 1 1 1", "COUNT 1 1 2000000", {"count.pcd:6: COUNT entry '2000000'"}}});
  // The least ASCII data: one digit and one separator a value, no final newline.
  const std::string tight = good.substr(0, good.find("1 2 3")) + "1 2 3\n4 5 6";
  EXPECT_EQ(ReadPcd(WriteBytes("tight.pcd", tight)).size(), 2u);
}

TEST(PcdReader, TruncatedBinaryData) {
  PointCloud3 c;
  for (int i = 0; i < 100; ++i) c.points.emplace_back(i, 2 * i, 3 * i);
  const std::string path = ScratchPath("full.pcd");
  WritePcd(path, c, PcdEncoding::kBinary);
  const std::string bytes = ReadBytes(path);
  // Keep the header and 600 of the 1200 data bytes (PCL pads the file to a page).
  const size_t data_start = bytes.find("DATA binary\n") + 12;
  const std::string cut = WriteBytes("truncated.pcd", bytes.substr(0, data_start + 600));
  const std::string e = ErrorOf([&] { ReadPcd(cut); });
  EXPECT_TRUE(Contains(e, "truncated.pcd")) << e;
  EXPECT_TRUE(Contains(e, "binary point data truncated: 600 bytes for 100 points")) << e;
  // A compressed file cut short: PCL's decompression fails.
  WritePcd(path, c, PcdEncoding::kBinaryCompressed);
  const std::string zbytes = ReadBytes(path);
  const size_t zstart = zbytes.find("DATA binary_compressed\n") + 23;
  const std::string zcut = WriteBytes("ztruncated.pcd", zbytes.substr(0, zstart + 8 + 10));
  const std::string ze = ErrorOf([&] { ReadPcd(zcut); });
  EXPECT_TRUE(Contains(ze, "ztruncated.pcd: compressed point data truncated")) << ze;
  // A block that claims to unpack far beyond what LZF can (a 2 GiB allocation from a
  // file of a few hundred bytes), and one whose LZF data is corrupt.
  std::string bomb = zbytes.substr(0, zstart);
  bomb.replace(bomb.find("WIDTH 100"), 9, "WIDTH 178956970");
  bomb.replace(bomb.find("POINTS 100"), 10, "POINTS 178956970");
  const uint32_t claim[2] = {16, 178956970u * 12u};
  bomb += std::string(reinterpret_cast<const char*>(claim), 8) + std::string(16, 'a');
  const std::string be = ErrorOf([&] { ReadPcd(WriteBytes("bomb.pcd", bomb)); });
  EXPECT_TRUE(Contains(be, "bomb.pcd: a compressed block of 16 bytes cannot unpack to")) << be;
  std::string corrupt = zbytes;
  for (size_t k = zstart + 8; k < zstart + 40; ++k) corrupt[k] = '\xff';
  const std::string ce = ErrorOf([&] { ReadPcd(WriteBytes("corrupt.pcd", corrupt)); });
  EXPECT_TRUE(Contains(ce, "corrupt.pcd: compressed point data corrupt")) << ce;
}

// Binary points with fields of every kind: x, y, z as double and float, intensity as an
// unsigned 16-bit integer, and fields that are skipped (a signed byte, a float with
// COUNT 3); the same points by point (binary) and by field (unpacked compressed data
// is what PCL's writer makes, tested by RoundTripEveryEncoding).
TEST(PcdReader, BinaryFieldsOfEveryType) {
  std::string pcd =
      "FIELDS x ring y z normal intensity\nSIZE 8 1 4 4 4 2\nTYPE F I F F F U\n"
      "COUNT 1 1 1 1 3 1\nWIDTH 3\nHEIGHT 1\nDATA binary\n";
  for (int i = 0; i < 3; ++i) {
    const double x = 0.5 + i;
    const int8_t ring = static_cast<int8_t>(-i);
    const float y = -1.25f * static_cast<float>(i), z = 100.0f, normal[3] = {1, 2, 3};
    const uint16_t intensity = static_cast<uint16_t>(60000 + i);
    pcd.append(reinterpret_cast<const char*>(&x), 8);
    pcd.append(reinterpret_cast<const char*>(&ring), 1);
    pcd.append(reinterpret_cast<const char*>(&y), 4);
    pcd.append(reinterpret_cast<const char*>(&z), 4);
    pcd.append(reinterpret_cast<const char*>(normal), 12);
    pcd.append(reinterpret_cast<const char*>(&intensity), 2);
  }
  const PointCloud3 c = ReadPcd(WriteBytes("types.pcd", pcd));
  ASSERT_EQ(c.size(), 3u);
  ASSERT_EQ(c.intensity.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(c.points[i], Eigen::Vector3d(0.5 + i, -1.25 * i, 100.0)) << i;
    EXPECT_EQ(c.intensity[i], 60000.0f + i) << i;
  }
}

TEST(VtkReader, LibpointmatcherCloud) {
  STRNAV_REQUIRE_DATA(path, "pointclouds/libpointmatcher/cloud.00000.vtk");
  const PointCloud3 c = ReadVtkPoints(path);
  ASSERT_EQ(c.size(), 24989u);
  // First point of the file: -3.79521 0.0131325 -0.95763.
  EXPECT_NEAR(c.points[0].x(), -3.79521, 1e-9);
  EXPECT_NEAR(c.points[0].y(), 0.0131325, 1e-9);
  EXPECT_NEAR(c.points[0].z(), -0.95763, 1e-9);
  EXPECT_EQ(ReadPointCloud(path).size(), c.size());
}

TEST(VtkReader, FreeLayoutAndBrokenFiles) {
  const std::string good =
      "# vtk DataFile Version 3.0\n\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n"
      "1 2 3 4\n5 6\n7 8 9\nVERTICES 3 6\n1 0\n1 1\n1 2\n";
  const PointCloud3 c = ReadVtkPoints(WriteBytes("good.vtk", good));
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c.points[1], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(c.points[2], Eigen::Vector3d(7, 8, 9));
  ExpectEditErrors(
      [](const std::string& f) { ReadVtkPoints(f); }, good,
      {{"coord.vtk", "5 6", "5 x6", {"coord.vtk:7:", "coordinate 2 of point 1"}},
       {"count.vtk",
        "POINTS 3 float",
        "POINTS 4 float",
        {"count.vtk:9: coordinate 0 of point 3 is not a number: 'VERTICES'"}},
       {"type.vtk", "POINTS 3 float", "POINTS 3 int", {"type.vtk:5:"}},
       {"binary.vtk", "ASCII", "BINARY", {"binary.vtk:3:", "BINARY"}},
       {"magic.vtk", "# vtk DataFile", "# vtx DataFile", {"magic.vtk:1:"}},
       {"dataset.vtk", "DATASET POLYDATA", "DATASET RECTILINEAR", {"dataset.vtk:4:"}}});
  std::string e;
  const std::string cut = good.substr(0, good.find("VERTICES"));
  std::string four = cut;
  four.replace(four.find("POINTS 3"), 8, "POINTS 4");
  e = ErrorOf([&] { ReadVtkPoints(WriteBytes("cut.vtk", four + "10 11\n")); });
  EXPECT_TRUE(Contains(e, "POINTS announced 4 points, the file ends after 11 coordinates")) << e;
  e = ErrorOf([&] { ReadVtkPoints(WriteBytes("more.vtk", four + "10 11 12 13\n")); });
  EXPECT_TRUE(Contains(e, "more.vtk:9: more coordinates than POINTS announced")) << e;
  // A count the file cannot hold is refused before the points are allocated (900
  // billion points were allocated first: std::bad_alloc, or the memory exhausted).
  std::string huge = cut;
  huge.replace(huge.find("POINTS 3"), 8, "POINTS 900000000000");
  e = ErrorOf([&] { ReadVtkPoints(WriteBytes("huge.vtk", huge)); });
  EXPECT_TRUE(Contains(e,
                       "huge.vtk:5: POINTS 900000000000 is more than the 18 bytes after it "
                       "can hold (at most 3 points)"))
      << e;
  // The least room: "0 0 0" per point, one separator between points, no final newline.
  const PointCloud3 tight = ReadVtkPoints(WriteBytes(
      "tight.vtk",
      "# vtk DataFile Version 3.0\n\nASCII\nDATASET POLYDATA\nPOINTS 2 float\n1 2 3\n4 5 6"));
  EXPECT_EQ(tight.size(), 2u);
  e = ErrorOf([&] { ReadPointCloud(WriteBytes("cloud.xyz", "1 2 3\n")); });
  EXPECT_TRUE(Contains(e, "unknown point cloud extension")) << e;
}

// libpointmatcher's own 2D CSV (no header: x , y) and a CSV with a header naming its
// columns in another order, with a column the reader ignores.
TEST(CsvReader, LibpointmatcherAndNamedColumns) {
  STRNAV_REQUIRE_DATA(path, "pointclouds/libpointmatcher/2D_oneBox.csv");
  const PointCloud3 box = ReadPointCloud(path);
  ASSERT_GT(box.size(), 100u);
  // First line of the file: 0.533677 , 1.01599.
  EXPECT_EQ(box.points[0], Eigen::Vector3d(0.533677, 1.01599, 0.0));
  EXPECT_TRUE(box.intensity.empty());
  const PointCloud3 c =
      ReadCsvPoints(WriteBytes("named.csv", "nx, z, y, x, intensity\n9, 3, 2, 1, 7\n9,6,5,4,8\n"));
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.points[1], Eigen::Vector3d(4, 5, 6));
  ASSERT_EQ(c.intensity.size(), 2u);
  EXPECT_EQ(c.intensity[0], 7.f);
  const PointCloud3 plain = ReadCsvPoints(WriteBytes("plain.csv", "1,2,3\n\n4,5,6\n"));
  EXPECT_EQ(plain.points[1], Eigen::Vector3d(4, 5, 6));
  std::string e = ErrorOf([&] { ReadCsvPoints(WriteBytes("bad.csv", "1,2,3\n4,x,6\n")); });
  EXPECT_TRUE(Contains(e, "bad.csv:2: column 2 is not a finite number: 'x'")) << e;
  e = ErrorOf([&] { ReadCsvPoints(WriteBytes("short.csv", "1,2,3\n4,5\n")); });
  EXPECT_TRUE(Contains(e, "short.csv:2: has 2 columns, column 3 expected")) << e;
  e = ErrorOf([&] { ReadCsvPoints(WriteBytes("nan.csv", "1,2,nan\n")); });
  EXPECT_TRUE(Contains(e, "nan.csv:1:")) << e;
  e = ErrorOf([&] { ReadCsvPoints(WriteBytes("noxy.csv", "a,b,c\n1,2,3\n")); });
  EXPECT_TRUE(Contains(e, "noxy.csv:1: the header names no x and y")) << e;
  e = ErrorOf([&] { ReadCsvPoints(WriteBytes("empty.csv", "x,y\n")); });
  EXPECT_TRUE(Contains(e, "no points")) << e;
}

// A KITTI velodyne scan: 16 bytes per point; a size that is not a multiple is refused.
TEST(KittiBinReader, PointsAndReflectance) {
  const float v[8] = {1.f, 2.f, 3.f, 0.5f, -4.f, 5.5f, 6.f, 0.25f};
  const std::string bytes(reinterpret_cast<const char*>(v), sizeof v);
  const PointCloud3 c = ReadPointCloud(WriteBytes("scan.bin", bytes));
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.points[1], Eigen::Vector3d(-4.0, 5.5, 6.0));
  EXPECT_EQ(c.intensity[0], 0.5f);
  const std::string e = ErrorOf([&] { ReadKittiBin(WriteBytes("cut.bin", bytes.substr(0, 20))); });
  EXPECT_TRUE(Contains(e, "20 bytes is not a whole number of KITTI points")) << e;
}

// An ASCII PLY read through PCL, and one without a z property.
TEST(PlyReader, AsciiVerticesAndMissingAxis) {
  const PointCloud3 c = ReadPointCloud(
      WriteBytes("v.ply",
                 "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                 "property float z\nproperty float intensity\nend_header\n1 2 3 9\n4 5 6 8\n"));
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.points[1], Eigen::Vector3d(4, 5, 6));
  ASSERT_EQ(c.intensity.size(), 2u);
  EXPECT_EQ(c.intensity[1], 8.f);
  const std::string e = ErrorOf([&] {
    ReadPly(WriteBytes("noz.ply",
                       "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                       "property float y\nend_header\n1 2\n"));
  });
  EXPECT_TRUE(Contains(e, "noz.ply")) << e;
}

// PCL's PLYReader allocates what a header's element count says: 1e9 vertices in a file of
// a few bytes (binary or ASCII) ended in std::bad_alloc. The counts are checked against the
// bytes after the header first; a binary file cut short, a header without end_header, a
// count that is not a number are errors naming the file.
TEST(PlyReader, CountsBeyondTheFileAreRefusedBeforeAllocating) {
  const std::string xyz = "property float x\nproperty float y\nproperty float z\nend_header\n";
  const std::string binary = "ply\nformat binary_little_endian 1.0\n";
  const std::string ascii = "ply\nformat ascii 1.0\n";
  const std::string twelve(12, '\0');
  for (const auto& [name, text, expected] :
       {std::tuple{
            "b.ply", binary + "element vertex 1000000000\n" + xyz + twelve,
            "b.ply: element 'vertex' of 1000000000 cannot be in the 12 bytes after the header"},
        std::tuple{"a.ply", ascii + "element vertex 1000000000\n" + xyz + "1 2 3\n",
                   "a.ply: element 'vertex' of 1000000000 cannot be in the 6 bytes after"},
        std::tuple{"cut.ply", binary + "element vertex 2\n" + xyz + twelve,
                   "cut.ply: element 'vertex' of 2 cannot be in the 12 bytes"},
        std::tuple{
            "faces.ply",
            binary + "element vertex 1\n" + xyz.substr(0, xyz.size() - 11) +
                "element face 900000000\nproperty list uchar int vertex_indices\nend_header\n" +
                twelve + "\3",
            "faces.ply: element 'face' of 900000000 cannot be in the 13 bytes"},
        std::tuple{"open.ply", ascii + "element vertex 1\n" + xyz.substr(0, xyz.size() - 11),
                   "open.ply: the PLY header has no end_header line"},
        std::tuple{"neg.ply", ascii + "element vertex -5\n" + xyz,
                   "neg.ply:3: element 'vertex': count '-5' is not a non-negative integer"},
        std::tuple{"not.ply", std::string("solid cube\n"), "not.ply: not a PLY file"}}) {
    const std::string e = ErrorOf([&, n = name, t = text] { ReadPly(WriteBytes(n, t)); });
    EXPECT_TRUE(Contains(e, expected)) << e;
  }
  // The same header with its 12 bytes reads.
  const PointCloud3 one =
      ReadPly(WriteBytes("one.ply", binary + "element vertex 1\n" + xyz + twelve));
  EXPECT_EQ(one.size(), 1u);
}

TEST(PointCloud, RemoveNonFinite) {
  PointCloud3 c;
  c.points = {{1, 2, 3}, {std::nan(""), 0, 0}, {4, 5, 6}};
  c.intensity = {1.f, 2.f, 3.f};
  size_t removed = 0;
  const PointCloud3 r = RemoveNonFinitePoints(c, &removed);
  EXPECT_EQ(removed, 1u);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r.intensity[1], 3.f);
}

}  // namespace
}  // namespace strnav::estimation
