#include "bag_structure.h"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <vector>

namespace strnav::estimation {
namespace {

constexpr uint64_t kMaxChunk = 1ULL << 30;  // uncompressed chunk size, bytes
constexpr uint32_t kMaxHeader = 64u << 20;  // a record header (connections carry definitions)

uint32_t Le32(const unsigned char* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}

// The fields of a record header (field_len, then name=value); `fail` for a field that
// runs past the header.
template <typename Fail>
std::map<std::string, std::string> HeaderFields(const unsigned char* h, uint32_t header_len,
                                                const Fail& fail) {
  std::map<std::string, std::string> fields;
  for (uint32_t k = 0; k < header_len;) {
    if (header_len - k < 4) fail("a header field is cut short");
    const uint32_t field_len = Le32(h + k);
    if (field_len > header_len - k - 4) fail("a header field runs past its header");
    const char* f = reinterpret_cast<const char*>(h + k + 4);
    const void* eq = std::memchr(f, '=', field_len);
    if (eq != nullptr) {
      const size_t name_len = static_cast<size_t>(static_cast<const char*>(eq) - f);
      fields[std::string(f, name_len)] = std::string(f + name_len + 1, field_len - name_len - 1);
    }
    k += 4 + field_len;
  }
  return fields;
}

}  // namespace

void CheckBagStructure(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw std::runtime_error(path + ": cannot read the bag (not a file)");
  const uint64_t size = std::filesystem::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read the bag (cannot open)");
  char magic[13] = {};
  in.read(magic, sizeof magic);
  if (!in || std::memcmp(magic, "#ROSBAG V2.0\n", sizeof magic) != 0) {
    throw std::runtime_error(path + ": cannot read the bag (not a ROS bag of version 2.0)");
  }
  uint64_t at = sizeof magic;
  auto fail = [&](uint64_t offset, const std::string& what) {
    throw std::runtime_error(path + ": cannot read the bag (offset " + std::to_string(offset) +
                             ": " + what + "; a corrupt or truncated bag)");
  };
  std::vector<unsigned char> header;
  while (at < size) {
    unsigned char len[4];
    if (size - at < 4) fail(at, "a record is cut short");
    in.seekg(static_cast<std::streamoff>(at));
    in.read(reinterpret_cast<char*>(len), 4);
    const uint32_t header_len = Le32(len);
    if (header_len > kMaxHeader || header_len > size - at - 4) {
      fail(at, "header_len " + std::to_string(header_len) + " runs past the end of the file");
    }
    header.resize(header_len);
    in.read(reinterpret_cast<char*>(header.data()), header_len);
    if (!in) fail(at, "cannot read a record header");
    const std::map<std::string, std::string> fields =
        HeaderFields(header.data(), header_len, [&](const std::string& what) { fail(at, what); });
    const uint64_t data_at = at + 4 + header_len;
    if (size - data_at < 4) fail(at, "the record has no data length");
    in.read(reinterpret_cast<char*>(len), 4);
    const uint32_t data_len = Le32(len);
    if (data_len > size - data_at - 4) {
      fail(at, "data_len " + std::to_string(data_len) + " runs past the end of the file");
    }
    const auto op = fields.find("op");
    const unsigned char kind = op != fields.end() && op->second.size() == 1 ? op->second[0] : 0;
    if (kind == 0x05) {  // a chunk: its uncompressed size
      const auto s = fields.find("size");
      const auto c = fields.find("compression");
      if (s == fields.end() || s->second.size() != 4) fail(at, "a chunk without its size");
      const uint32_t chunk = Le32(reinterpret_cast<const unsigned char*>(s->second.data()));
      if (chunk > kMaxChunk)
        fail(at, "a chunk of " + std::to_string(chunk) + " bytes (at most 1 GiB)");
      if (c != fields.end() && c->second == "none" && chunk != data_len) {
        fail(at, "an uncompressed chunk of size " + std::to_string(chunk) + " holds " +
                     std::to_string(data_len) + " bytes");
      }
      if (c != fields.end() && c->second == "none") {
        // Its records: each header and data within the chunk (librosbag parses a message
        // header past its buffer otherwise).
        std::vector<unsigned char> d(data_len);
        in.read(reinterpret_cast<char*>(d.data()), static_cast<std::streamsize>(data_len));
        if (!in) fail(at, "cannot read a chunk");
        const uint64_t n = data_len, base = data_at + 4;
        for (uint64_t k = 0; k < n;) {
          auto inner = [&](const std::string& what) { fail(base + k, what + " (in a chunk)"); };
          if (n - k < 4) inner("a record is cut short");
          const uint32_t hl = Le32(d.data() + k);
          if (hl > n - k - 4) inner("header_len " + std::to_string(hl) + " runs past the chunk");
          HeaderFields(d.data() + k + 4, hl, inner);
          if (n - k - 4 - hl < 4) inner("the record has no data length");
          const uint32_t dl = Le32(d.data() + k + 4 + hl);
          if (dl > n - k - 8 - hl) inner("data_len " + std::to_string(dl) + " runs past the chunk");
          k += 8 + static_cast<uint64_t>(hl) + dl;
        }
      }
    } else if (kind == 0x03) {  // the bag header: where the index starts
      const auto i = fields.find("index_pos");
      if (i != fields.end() && i->second.size() == 8) {
        uint64_t index_pos = 0;
        for (int b = 7; b >= 0; --b)
          index_pos =
              (index_pos << 8) | static_cast<unsigned char>(i->second[static_cast<size_t>(b)]);
        if (index_pos > size)
          fail(at, "index_pos " + std::to_string(index_pos) + " lies past the end");
      }
    }
    at = data_at + 4 + data_len;
  }
}

}  // namespace strnav::estimation
