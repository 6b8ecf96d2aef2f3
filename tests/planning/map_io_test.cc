#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <gtest/gtest.h>
#include <png.h>
#include <zlib.h>

#include "../common/temp_files.h"
#include "data_dir.h"
#include "strnav/planning/map_io.h"

namespace strnav::planning {
namespace {

namespace fs = std::filesystem;

fs::path Scratch() {
  const fs::path d = fs::temp_directory_path() / "strnav_map_io_test";
  fs::create_directories(d);
  return d;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(RosMap, Nav2TestMapPgmAndPngAgree) {
  STRNAV_REQUIRE_DATA(yaml, "ros_maps/testmap.yaml");
  const OccupancyGrid png = LoadRosMap(yaml);  // the YAML names testmap.png
  EXPECT_EQ(png.width(), 10);
  EXPECT_EQ(png.height(), 10);
  EXPECT_DOUBLE_EQ(png.resolution_m(), 0.1);
  EXPECT_DOUBLE_EQ(png.origin_x_m(), 2.0);
  EXPECT_DOUBLE_EQ(png.origin_yaw_rad(), 1.0);
  // The PGM of the same map (image row 0 = top): the bottom image row is all free,
  // the left column occupied above it; the 2x4 block at image rows 1-4, columns 6-7.
  EXPECT_EQ(png.at({0, 0}), Cell::kFree);
  EXPECT_EQ(png.at({0, 9}), Cell::kOccupied);
  EXPECT_EQ(png.at({6, 8}), Cell::kOccupied);
  EXPECT_EQ(png.at({5, 8}), Cell::kFree);
  const fs::path copy = Scratch() / "testmap_pgm.yaml";
  std::ofstream(copy) << "image: " << fs::path(yaml).parent_path() / "testmap.pgm"
                      << "\nresolution: 0.1\norigin: [2.0, 3.0, 1.0]\noccupied_thresh: 0.65\n"
                         "free_thresh: 0.196\nnegate: 0\nmode: trinary\n";
  const OccupancyGrid pgm = LoadRosMap(copy.string());
  EXPECT_EQ(pgm.cells(), png.cells());
}

TEST(RosMap, DepotLoadsWithItsOwnThresholds) {
  STRNAV_REQUIRE_DATA(yaml, "ros_maps/depot.yaml");
  const OccupancyGrid g = LoadRosMap(yaml);
  EXPECT_EQ(g.width(), 604);
  EXPECT_EQ(g.height(), 307);
  EXPECT_DOUBLE_EQ(g.resolution_m(), 0.05);
  // The first pixel is 0xcd = 205: p = 50/255 = 0.196, below depot's free_thresh of
  // 0.25, so free (with Nav2's testmap thresholds, 0.196, it would be unknown).
  EXPECT_EQ(g.at({0, 306}), Cell::kFree);
  size_t free = 0, occ = 0;
  for (Cell c : g.cells()) {
    free += c == Cell::kFree;
    occ += c == Cell::kOccupied;
  }
  EXPECT_GT(free, g.cells().size() / 4);
  EXPECT_GT(occ, 1000u);
}

TEST(RosMap, SaveThenLoadRoundTrip) {
  OccupancyGrid g(7, 5, 0.25, -1.5, 2.0, Cell::kFree, 0.3);
  g.set({1, 1}, Cell::kOccupied);
  g.set({6, 4}, Cell::kUnknown);
  const fs::path yaml = Scratch() / "roundtrip.yaml";
  SaveRosMap(yaml.string(), g);
  EXPECT_EQ(strnav::testing::TempFilesBeside(yaml), 0);
  const OccupancyGrid back = LoadRosMap(yaml.string());
  EXPECT_EQ(back.cells(), g.cells());
  EXPECT_DOUBLE_EQ(back.resolution_m(), 0.25);
  EXPECT_DOUBLE_EQ(back.origin_x_m(), -1.5);
  EXPECT_DOUBLE_EQ(back.origin_yaw_rad(), 0.3);
}

TEST(RosMap, BrokenFilesNameTheProblem) {
  const fs::path d = Scratch();
  OccupancyGrid g(3, 3, 1.0, 0, 0);
  SaveRosMap((d / "ok.yaml").string(), g);
  auto yaml_with = [&](const std::string& name, const std::string& text) {
    const fs::path p = d / name;
    std::ofstream(p) << text;
    return ErrorOf([&] { LoadRosMap(p.string()); });
  };
  const std::string base = "image: ok.pgm\nresolution: 1\norigin: [0, 0, 0]\n";
  EXPECT_NE(yaml_with("a.yaml", base + "free_thresh: 0.2\n").find("occupied_thresh"),
            std::string::npos);
  EXPECT_NE(yaml_with("c.yaml",
                      "image: ok.pgm\nresolution: -1\norigin: [0, 0, 0]\n"
                      "occupied_thresh: 0.6\nfree_thresh: 0.2\n")
                .find(":2: resolution: -1 is not within"),
            std::string::npos);
  EXPECT_NE(yaml_with("d.yaml",
                      "image: ok.pgm\nresolution: abc\norigin: [0, 0, 0]\n"
                      "occupied_thresh: 0.6\nfree_thresh: 0.2\n")
                .find(":2: resolution: bad value"),
            std::string::npos);
  EXPECT_NE(yaml_with("e.yaml",
                      "image: missing.pgm\nresolution: 1\norigin: [0, 0, 0]\n"
                      "occupied_thresh: 0.6\nfree_thresh: 0.2\n")
                .find("not found"),
            std::string::npos);
  EXPECT_NE(
      yaml_with("f.yaml", base + "occupied_thresh: 0.1\nfree_thresh: 0.2\n").find("free_thresh"),
      std::string::npos);
  EXPECT_NE(yaml_with("g.yaml",
                      "image: ok.pgm\nresolution: 1\norigin: [0, 0]\n"
                      "occupied_thresh: 0.6\nfree_thresh: 0.2\n")
                .find("origin"),
            std::string::npos);
  EXPECT_NE(yaml_with("h.yaml", base + "occupied_thresh: 0.6\nfree_thresh: 0.2\nmode: fancy\n")
                .find("mode"),
            std::string::npos);
  EXPECT_NE(yaml_with("i.yaml", "image: [unclosed\n").find("i.yaml"), std::string::npos);
  std::ofstream(d / "garbage.pgm") << "P5\n3 3\n255\n";  // truncated pixel data
  EXPECT_NE(yaml_with("j.yaml",
                      "image: garbage.pgm\nresolution: 1\norigin: [0, 0, 0]\n"
                      "occupied_thresh: 0.6\nfree_thresh: 0.2\n")
                .find("cannot decode"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { LoadRosMap((d / "nope.yaml").string()); }).find("cannot open"),
            std::string::npos);
  EXPECT_NE(yaml_with("k.yaml", base + "occupied_thresh: .nan\nfree_thresh: 0.2\n")
                .find(":4: occupied_thresh:"),
            std::string::npos);
  EXPECT_NE(yaml_with("l.yaml", base + "occupied_thresh: 0.6\nfree_thresh: 0.2\nnegate: 2\n")
                .find(":6: negate:"),
            std::string::npos);
  // An image whose header declares more than kMaxMapCells pixels is refused before it
  // is decoded (no allocation of 4e8 cells).
  std::ofstream(d / "huge.pgm") << "P5\n# a comment\n20000 20000\n255\n";
  EXPECT_NE(yaml_with("m.yaml",
                      "image: huge.pgm\nresolution: 1\norigin: [0, 0, 0]\n"
                      "occupied_thresh: 0.6\nfree_thresh: 0.2\n")
                .find("20000 x 20000 pixels"),
            std::string::npos);
  // The same for a PNG: its IHDR declares 100000 x 100000 pixels, a few bytes of data
  // follow (the signature, then IHDR, IDAT and IEND chunks with their CRCs).
  auto chunk = [](const std::string& type, const std::string& data) {
    std::string c;
    for (int k = 3; k >= 0; --k) c += static_cast<char>((data.size() >> (8 * k)) & 0xff);
    const std::string body = type + data;
    const uLong crc =
        crc32(0, reinterpret_cast<const Bytef*>(body.data()), static_cast<uInt>(body.size()));
    c += body;
    for (int k = 3; k >= 0; --k) c += static_cast<char>((crc >> (8 * k)) & 0xff);
    return c;
  };
  const std::string side = std::string("\x00\x01\x86\xa0", 4);  // 100000, big-endian
  const std::string idat = std::string("\x78\x9c\x63\x00\x00\x00\x01\x00\x01", 9);
  std::ofstream(d / "huge.png", std::ios::binary)
      << std::string("\x89PNG\r\n\x1a\n", 8)
      << chunk("IHDR", side + side + std::string("\x08\x00\x00\x00\x00", 5)) << chunk("IDAT", idat)
      << chunk("IEND", "");
  EXPECT_NE(yaml_with("p.yaml",
                      "image: huge.png\nresolution: 1\norigin: [0, 0, 0]\n"
                      "occupied_thresh: 0.6\nfree_thresh: 0.2\n")
                .find("huge.png: 100000 x 100000 pixels: at most 100000000 cells are read"),
            std::string::npos);
}

// The keys map_server does not read (Nav2's map_type, say) are ignored with one
// warning naming them all and the line of the first.
TEST(RosMap, UnknownKeysAreIgnoredWithOneWarning) {
  const fs::path d = Scratch();
  SaveRosMap((d / "w.yaml").string(), OccupancyGrid(3, 3, 1.0, 0, 0));
  std::ofstream(d / "nav2.yaml") << "image: w.pgm\nmode: trinary\nresolution: 0.5\n"
                                    "origin: [0, 0, 0]\nnegate: false\noccupied_thresh: 0.65\n"
                                    "free_thresh: 0.25\nmap_type: occupancy\ncolour: 1\n";
  std::vector<std::string> warnings;
  const OccupancyGrid g = LoadRosMap((d / "nav2.yaml").string(), &warnings);
  EXPECT_EQ(g.width(), 3);
  EXPECT_DOUBLE_EQ(g.resolution_m(), 0.5);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(
      warnings[0].find("nav2.yaml:8: ignored keys map_server does not read: map_type, colour"),
      std::string::npos)
      << warnings[0];
}

// A 4 x 1 grey+alpha image (PAM) read in each mode: pixel values 0, 100, 200, 254, the
// last one fully transparent.
TEST(RosMap, EveryModeReadsAsMapServerDoes) {
  const fs::path d = Scratch();
  {
    std::ofstream f(d / "modes.pam", std::ios::binary);
    f << "P7\nWIDTH 4\nHEIGHT 1\nDEPTH 2\nMAXVAL 255\nTUPLTYPE GRAYSCALE_ALPHA\nENDHDR\n";
    const unsigned char px[8] = {0, 255, 100, 255, 200, 255, 254, 0};
    f.write(reinterpret_cast<const char*>(px), sizeof(px));
  }
  auto cells = [&](const std::string& extra) {
    std::ofstream(d / "modes.yaml") << "image: modes.pam\nresolution: 1\norigin: [0, 0, 0]\n"
                                       "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
                                    << extra;
    const OccupancyGrid g = LoadRosMap((d / "modes.yaml").string());
    std::vector<Cell> v;
    for (int c = 0; c < 4; ++c) v.push_back(g.at({c, 0}));
    return v;
  };
  const Cell F = Cell::kFree, O = Cell::kOccupied, U = Cell::kUnknown;
  // trinary: occupancy (255 - p) / 255 = 1, 0.61, 0.22, 0.004; alpha is not read.
  EXPECT_EQ(cells("mode: trinary\n"), (std::vector<Cell>{O, U, U, F}));
  EXPECT_EQ(cells(""), (std::vector<Cell>{O, U, U, F}));
  // negate: occupancy p / 255 = 0, 0.39, 0.78, 0.996.
  EXPECT_EQ(cells("negate: 1\n"), (std::vector<Cell>{F, U, O, O}));
  EXPECT_EQ(cells("negate: true\n"), (std::vector<Cell>{F, U, O, O}));
  // scale: as trinary, and the transparent pixel is unknown.
  EXPECT_EQ(cells("mode: scale\n"), (std::vector<Cell>{O, U, U, U}));
  // raw: p is the occupancy in percent (0 free, 100 occupied, above 100 unknown), negate
  // not applied.
  EXPECT_EQ(cells("mode: raw\n"), (std::vector<Cell>{F, O, U, U}));
  EXPECT_EQ(cells("mode: raw\nnegate: 1\n"), (std::vector<Cell>{F, O, U, U}));
}

// Every image kind map_server maps come in decodes to the same three cells: black is
// occupied, 205 grey unknown, 254 free (trinary, thresholds 0.65 / 0.196).
TEST(RosMap, EveryImageKindDecodesToTheSameCells) {
  const fs::path d = Scratch();
  auto load = [&](const std::string& image, const std::string& bytes) {
    std::ofstream(d / image, std::ios::binary) << bytes;
    std::ofstream(d / "kind.yaml") << "image: " << image
                                   << "\nresolution: 1\norigin: [0, 0, 0]\n"
                                      "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
    return LoadRosMap((d / "kind.yaml").string());
  };
  auto cells = [&](const std::string& image, const std::string& bytes) {
    const OccupancyGrid g = load(image, bytes);
    EXPECT_EQ(g.width(), 3) << image;
    EXPECT_EQ(g.height(), 1) << image;
    std::vector<Cell> v;
    for (int c = 0; c < g.width(); ++c) v.push_back(g.at({c, 0}));
    return v;
  };
  auto error = [&](const std::string& image, const std::string& bytes) {
    return ErrorOf([&] { load(image, bytes); });
  };
  auto png = [](uint32_t format, const std::vector<uint8_t>& samples,
                const std::vector<uint8_t>& colormap = {}) {
    png_image im{};
    im.version = PNG_IMAGE_VERSION;
    im.width = 3;
    im.height = 1;
    im.format = format;
    im.colormap_entries = static_cast<uint32_t>(colormap.size() / 3);
    png_alloc_size_t bytes = 0;
    png_image_write_to_memory(&im, nullptr, &bytes, 0, samples.data(), 0,
                              colormap.empty() ? nullptr : colormap.data());
    std::string out(bytes, '\0');
    EXPECT_NE(png_image_write_to_memory(&im, out.data(), &bytes, 0, samples.data(), 0,
                                        colormap.empty() ? nullptr : colormap.data()),
              0);
    return out;
  };
  const Cell F = Cell::kFree, O = Cell::kOccupied, U = Cell::kUnknown;
  const std::vector<Cell> expected{O, U, F};
  EXPECT_EQ(cells("plain.pgm", "P2\n# plain\n3 1\n255\n0 205 254\n"), expected);
  EXPECT_EQ(cells("raw.pgm", std::string("P5\n3 1\n255\n\x00\xcd\xfe", 14)), expected);
  // maxval 15: 12 scales to 204, 15 to 255.
  EXPECT_EQ(cells("fifteen.pgm", "P2\n3 1\n15\n0 12 15\n"), expected);
  // PBM: 1 is black.
  EXPECT_EQ(cells("bits.pbm", "P1\n3 1\n1 0 0\n"), (std::vector<Cell>{O, F, F}));
  // PPM: the mean of the three channels.
  EXPECT_EQ(cells("colour.ppm", "P3\n3 1\n255\n0 0 0  255 205 155  254 254 254\n"), expected);
  EXPECT_EQ(cells("grey.png", png(PNG_FORMAT_GRAY, {0, 205, 254})), expected);
  EXPECT_EQ(cells("rgba.png",
                  png(PNG_FORMAT_RGBA, {0, 0, 0, 255, 255, 205, 155, 255, 254, 254, 254, 255})),
            expected);
  EXPECT_EQ(cells("palette.png",
                  png(PNG_FORMAT_RGB_COLORMAP, {2, 1, 0}, {254, 254, 254, 205, 205, 205, 0, 0, 0})),
            expected);
  // Refused, with why: 16-bit samples, truncated data, neither format.
  EXPECT_NE(error("deep.pgm", std::string("P5\n3 1\n65535\n\0\0\0\0\0\0", 20))
                .find("only 8-bit images are supported"),
            std::string::npos);
  const std::vector<uint8_t> linear(6, 0);
  png_image deep{};
  deep.version = PNG_IMAGE_VERSION;
  deep.width = 3;
  deep.height = 1;
  deep.format = PNG_FORMAT_LINEAR_Y;
  png_alloc_size_t deep_bytes = 0;
  png_image_write_to_memory(&deep, nullptr, &deep_bytes, 0, linear.data(), 0, nullptr);
  std::string deep_png(deep_bytes, '\0');
  ASSERT_NE(
      png_image_write_to_memory(&deep, deep_png.data(), &deep_bytes, 0, linear.data(), 0, nullptr),
      0);
  EXPECT_NE(error("deep.png", deep_png).find("only 8-bit images are supported"), std::string::npos);
  const std::string grey = png(PNG_FORMAT_GRAY, {0, 205, 254});
  EXPECT_NE(error("cut.png", grey.substr(0, grey.size() - 20)).find("cannot decode the image"),
            std::string::npos);
  EXPECT_NE(error("cut.pbm", "P4\n30 2\n").find("cannot decode the image"), std::string::npos);
  EXPECT_NE(error("cut.ppm", "P3\n3 1\n255\n0 0 0 7\n").find("cannot decode the image"),
            std::string::npos);
  EXPECT_NE(error("text.pgm", "hello\n").find("neither PNG nor"), std::string::npos);
  EXPECT_NE(error("deep.pam", "P7\nWIDTH 1\nHEIGHT 1\nDEPTH 9\nMAXVAL 255\nENDHDR\n")
                .find("9 samples per pixel"),
            std::string::npos);
}

TEST(MovingAi, ArenaMapAndScenarios) {
  STRNAV_REQUIRE_DATA(map, "movingai/arena.map");
  STRNAV_REQUIRE_DATA(scen, "movingai/arena.map.scen");
  const OccupancyGrid g = LoadMovingAiMap(map);
  EXPECT_EQ(g.width(), 49);
  EXPECT_EQ(g.height(), 49);
  EXPECT_EQ(g.at({0, 0}), Cell::kOccupied);  // 'T'
  const auto s = LoadMovingAiScenarios(scen);
  ASSERT_EQ(s.size(), 130u);
  EXPECT_EQ(s[0].start_x, 19);
  EXPECT_EQ(s[0].goal_y, 29);
  EXPECT_DOUBLE_EQ(s[1].optimal_length, 2.41421356);
  EXPECT_EQ(g.at({s[0].start_x, s[0].start_y}), Cell::kFree);
}

TEST(MovingAi, CrlfStreetMap) {
  STRNAV_REQUIRE_DATA(map, "movingai/Berlin_0_256.map");
  const OccupancyGrid g = LoadMovingAiMap(map);
  EXPECT_EQ(g.width(), 256);
  EXPECT_EQ(g.height(), 256);
}

TEST(MovingAi, BrokenCopiesNameTheLine) {
  STRNAV_REQUIRE_DATA(map, "movingai/arena.map");
  std::ifstream in(map);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  const fs::path d = Scratch();
  auto write = [&](const std::string& name, const std::vector<std::string>& ls) {
    std::ofstream out(d / name);
    for (const auto& l : ls) out << l << "\n";
    return (d / name).string();
  };
  std::vector<std::string> truncated(lines.begin(), lines.begin() + 20);
  EXPECT_NE(ErrorOf([&] { LoadMovingAiMap(write("t.map", truncated)); }).find("truncated"),
            std::string::npos);
  std::vector<std::string> short_row = lines;
  short_row[10].pop_back();
  EXPECT_NE(ErrorOf([&] { LoadMovingAiMap(write("s.map", short_row)); }).find("line 11"),
            std::string::npos);
  std::vector<std::string> bad_type = lines;
  bad_type[0] = "type hex";
  EXPECT_NE(ErrorOf([&] { LoadMovingAiMap(write("b.map", bad_type)); }).find("line 1"),
            std::string::npos);
  std::vector<std::string> odd_char = lines;
  odd_char[10][3] = 'x';
  EXPECT_NE(ErrorOf([&] {
              LoadMovingAiMap(write("c.map", odd_char));
            }).find("line 11: column 3: 'x' is not a map character"),
            std::string::npos);
  std::vector<std::string> extra = lines;
  extra.push_back(lines.back());
  EXPECT_NE(ErrorOf([&] { LoadMovingAiMap(write("e.map", extra)); }).find("more map rows than"),
            std::string::npos);
  // A 120-byte file declaring 2e9 columns is refused before anything is allocated.
  EXPECT_NE(ErrorOf([&] {
              LoadMovingAiMap(
                  write("w.map", {"type octile", "height 1", "width 2000000000", "map", "..."}));
            }).find("width 2000000000 x height 1 cells, the file has"),
            std::string::npos);
  std::ofstream(d / "empty.scen") << "version 1\n";
  EXPECT_NE(
      ErrorOf([&] { LoadMovingAiScenarios((d / "empty.scen").string()); }).find("no scenario"),
      std::string::npos);
  std::ofstream(d / "bad.scen") << "version 1\n0\tarena.map\t49\t49\t1\t2\n";
  EXPECT_NE(ErrorOf([&] { LoadMovingAiScenarios((d / "bad.scen").string()); }).find("line 2"),
            std::string::npos);
  // A goal off the map used to count as a failed query (exit 0), a length of 1e300 as a
  // length error.
  for (const auto& [line, expected] :
       {std::pair{"0\tarena.map\t49\t49\t19\t26\t1900000000\t29\t3",
                  "line 3: goal (1900000000, 29) lies outside the 49 x 49 map"},
        std::pair{"0\tarena.map\t49\t49\t-1\t26\t19\t29\t3",
                  "line 3: start (-1, 26) lies outside the 49 x 49 map"},
        std::pair{"0\tarena.map\t49\t49\t19\t26\t19\t29\t1e300",
                  "line 3: optimal length 1e+300 is not within [0, 3395.5"},
        std::pair{"0\tarena.map\t49\t49\t19\t26\t19\t29\t-1",
                  "line 3: optimal length -1 is not within"},
        std::pair{"0\tarena.map\t0\t49\t0\t0\t0\t0\t0", "line 3: map size 0 x 49 is not within"}}) {
    std::ofstream(d / "off.scen") << "version 1\n0\tarena.map\t49\t49\t19\t26\t19\t29\t3\n"
                                  << line << "\n";
    const std::string e = ErrorOf([&] { LoadMovingAiScenarios((d / "off.scen").string()); });
    EXPECT_NE(e.find(expected), std::string::npos) << e;
  }
}

}  // namespace
}  // namespace strnav::planning
