#include "bag_structure.h"

#include <bzlib.h>
#include <roslz4/lz4s.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>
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

// The op of a record header's fields (0 when it has none).
unsigned char Op(const std::map<std::string, std::string>& fields) {
  const auto op = fields.find("op");
  return op != fields.end() && op->second.size() == 1 ? static_cast<unsigned char>(op->second[0])
                                                      : 0;
}

// The records of a chunk's (uncompressed) data: each header and its data within it.
// `fail(k, what)` for the record at byte k. Returns the offsets an index entry may point
// at: a message data record (op 0x02), or connection records (op 0x07) followed by one,
// as librosbag reads past connection records to the message.
template <typename Fail>
std::set<uint32_t> CheckChunkRecords(const std::vector<unsigned char>& d, const Fail& fail) {
  const uint64_t n = d.size();
  std::vector<std::pair<uint32_t, unsigned char>> records;  // offset, op
  for (uint64_t k = 0; k < n;) {
    auto inner = [&](const std::string& what) { fail(k, what); };
    if (n - k < 4) inner("a record is cut short");
    const uint32_t hl = Le32(d.data() + k);
    if (hl > n - k - 4) inner("header_len " + std::to_string(hl) + " runs past the chunk");
    records.emplace_back(static_cast<uint32_t>(k), Op(HeaderFields(d.data() + k + 4, hl, inner)));
    if (n - k - 4 - hl < 4) inner("the record has no data length");
    const uint32_t dl = Le32(d.data() + k + 4 + hl);
    if (dl > n - k - 8 - hl) inner("data_len " + std::to_string(dl) + " runs past the chunk");
    k += 8 + static_cast<uint64_t>(hl) + dl;
  }
  std::set<uint32_t> message_starts;
  bool message_follows = false;
  for (auto r = records.rbegin(); r != records.rend(); ++r) {
    message_follows = r->second == 0x02 || (r->second == 0x07 && message_follows);
    if (message_follows) message_starts.insert(r->first);
  }
  return message_starts;
}

// A bz2 chunk's data, unpacked piece by piece (bzip2 has no useful bound on its ratio: the
// memory grows with what the data holds, never past the declared `size`, at most 1 GiB).
template <typename Fail>
std::vector<unsigned char> UnpackBz2(std::vector<unsigned char>& packed, uint32_t size,
                                     const Fail& fail) {
  std::vector<unsigned char> out;
  bz_stream s{};
  if (BZ2_bzDecompressInit(&s, 0, 0) != BZ_OK) fail("cannot be unpacked (libbz2)");
  s.next_in = reinterpret_cast<char*>(packed.data());
  s.avail_in = static_cast<unsigned>(packed.size());
  int rc = BZ_OK;
  while (rc == BZ_OK) {
    const size_t have = out.size();
    const size_t piece = std::min<size_t>(size - have + 1, size_t{1} << 20);  // +1: sees excess
    out.resize(have + piece);
    s.next_out = reinterpret_cast<char*>(out.data() + have);
    s.avail_out = static_cast<unsigned>(piece);
    rc = BZ2_bzDecompress(&s);
    out.resize(have + piece - s.avail_out);
    if (out.size() > size) break;
    if (rc == BZ_OK && s.avail_in == 0 && s.avail_out != 0) break;  // input ran out
  }
  BZ2_bzDecompressEnd(&s);
  if (out.size() > size) fail("unpacks to more than its size " + std::to_string(size));
  if (rc != BZ_STREAM_END) {
    fail(rc == BZ_OK ? std::string("is cut short")
                     : "holds corrupt bzip2 data (libbz2 error " + std::to_string(rc) + ")");
  }
  if (out.size() != size)
    fail("of size " + std::to_string(size) + " unpacks to " + std::to_string(out.size()) +
         " bytes");
  return out;
}

// An lz4 chunk's data (roslz4's framing). LZ4 unpacks at most 255 bytes from one, so a
// size above that ratio is refused before anything of that size is allocated.
template <typename Fail>
std::vector<unsigned char> UnpackLz4(std::vector<unsigned char>& packed, uint32_t size,
                                     const Fail& fail) {
  if (size > 255 * static_cast<uint64_t>(packed.size()) + 4096) {
    fail("of " + std::to_string(packed.size()) + " bytes cannot unpack to its size " +
         std::to_string(size));
  }
  std::vector<unsigned char> out(size);
  unsigned out_size = size;
  const int rc = roslz4_buffToBuffDecompress(reinterpret_cast<char*>(packed.data()),
                                             static_cast<unsigned>(packed.size()),
                                             reinterpret_cast<char*>(out.data()), &out_size);
  if (rc == ROSLZ4_OUTPUT_SMALL) fail("unpacks to more than its size " + std::to_string(size));
  if (rc != ROSLZ4_OK) fail("holds corrupt lz4 data (roslz4 error " + std::to_string(rc) + ")");
  if (out_size != size)
    fail("of size " + std::to_string(size) + " unpacks to " + std::to_string(out_size) + " bytes");
  return out;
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
  std::set<uint64_t> chunk_starts;    // the chunk records' offsets in the file
  std::set<uint32_t> message_starts;  // where the last chunk's index entries may point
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
    const unsigned char kind = Op(fields);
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
      const std::string compression = c == fields.end() ? "none" : c->second;
      // Its records: each header and data within the chunk (librosbag parses a message
      // header past its buffer otherwise), after unpacking a compressed chunk.
      std::vector<unsigned char> d(data_len);
      in.read(reinterpret_cast<char*>(d.data()), static_cast<std::streamsize>(data_len));
      if (!in) fail(at, "cannot read a chunk");
      chunk_starts.insert(at);
      if (compression == "none") {
        message_starts = CheckChunkRecords(d, [&](uint64_t k, const std::string& what) {
          fail(data_at + 4 + k, what + " (in a chunk)");
        });
      } else if (compression == "bz2" || compression == "lz4") {
        auto in_chunk = [&](const std::string& what) {
          fail(at, (compression == "lz4" ? "an " : "a ") + compression + " chunk " + what);
        };
        const std::vector<unsigned char> raw =
            compression == "bz2" ? UnpackBz2(d, chunk, in_chunk) : UnpackLz4(d, chunk, in_chunk);
        message_starts = CheckChunkRecords(raw, [&](uint64_t k, const std::string& what) {
          fail(at, what + " (in " + std::string(compression == "lz4" ? "an " : "a ") + compression +
                       " chunk, at byte " + std::to_string(k) + " of its unpacked data)");
        });
      } else {
        fail(at, "a chunk compressed as '" + compression + "' (none, bz2 or lz4)");
      }
    } else if (kind == 0x04) {  // the index of the chunk before: entries of (time, offset)
      const auto ver = fields.find("ver");
      const auto count = fields.find("count");
      if (ver != fields.end() && ver->second.size() == 4 &&
          Le32(reinterpret_cast<const unsigned char*>(ver->second.data())) == 1) {
        if (count == fields.end() || count->second.size() != 4)
          fail(at, "an index without its count");
        const uint64_t entries = Le32(reinterpret_cast<const unsigned char*>(count->second.data()));
        if (entries * 12 != data_len) {
          fail(at, "an index of " + std::to_string(entries) + " entries holds " +
                       std::to_string(data_len) + " bytes");
        }
        std::vector<unsigned char> d(data_len);
        in.read(reinterpret_cast<char*>(d.data()), static_cast<std::streamsize>(data_len));
        if (!in) fail(at, "cannot read an index");
        for (uint64_t e = 0; e < entries; ++e) {
          const uint32_t offset = Le32(d.data() + 12 * e + 8);
          if (message_starts.count(offset) == 0) {
            fail(at, "index entry " + std::to_string(e) + " points at byte " +
                         std::to_string(offset) + " of its chunk, where no message starts");
          }
        }
      }
    } else if (kind == 0x06) {  // a chunk's info: where the chunk is
      const auto pos = fields.find("chunk_pos");
      if (pos == fields.end() || pos->second.size() != 8)
        fail(at, "a chunk info without chunk_pos");
      uint64_t chunk_pos = 0;
      for (int b = 7; b >= 0; --b)
        chunk_pos =
            (chunk_pos << 8) | static_cast<unsigned char>(pos->second[static_cast<size_t>(b)]);
      if (chunk_starts.count(chunk_pos) == 0)
        fail(at, "chunk_pos " + std::to_string(chunk_pos) + " is not where a chunk starts");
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
