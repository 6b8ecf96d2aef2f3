#include "strnav/common/text_lines.h"

#include <bzlib.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace strnav::text {
namespace {

std::string Bunzip2(const std::string& path, const std::string& compressed, size_t max_bytes) {
  std::string out;
  bz_stream s{};
  size_t in_pos = 0;
  char buffer[1 << 16];
  // A .bz2 file may hold several concatenated streams (pbzip2, `cat a.bz2 b.bz2`).
  while (in_pos < compressed.size()) {
    s = bz_stream{};
    if (BZ2_bzDecompressInit(&s, 0, 0) != BZ_OK)
      throw std::runtime_error(path + ": cannot initialize libbz2");
    s.next_in = const_cast<char*>(compressed.data() + in_pos);
    s.avail_in = static_cast<unsigned>(compressed.size() - in_pos);
    int rc = BZ_OK;
    while (rc == BZ_OK) {
      s.next_out = buffer;
      s.avail_out = sizeof(buffer);
      rc = BZ2_bzDecompress(&s);
      const size_t piece = sizeof(buffer) - s.avail_out;
      if (piece > max_bytes - out.size()) {
        BZ2_bzDecompressEnd(&s);
        throw std::runtime_error(path + ": decompresses to more than " + SizeText(max_bytes) +
                                 " (a bzip2 bomb?)");
      }
      out.append(buffer, piece);
      if (rc == BZ_OK && s.avail_in == 0 && s.avail_out != 0) break;  // input ran out
    }
    const size_t consumed = compressed.size() - in_pos - s.avail_in;
    BZ2_bzDecompressEnd(&s);
    if (rc != BZ_STREAM_END) {
      throw std::runtime_error(
          path + ": " +
          (rc == BZ_OK ? std::string("truncated bzip2 stream")
                       : "corrupt bzip2 data (libbz2 error " + std::to_string(rc) + ")") +
          " after " + std::to_string(out.size()) + " decompressed bytes");
    }
    in_pos += consumed;
  }
  return out;
}

}  // namespace

std::string SizeText(size_t bytes) {
  constexpr size_t kMiB = size_t{1} << 20, kGiB = size_t{1} << 30;
  if (bytes >= kGiB && bytes % kGiB == 0) return std::to_string(bytes / kGiB) + " GiB";
  if (bytes >= kMiB && bytes % kMiB == 0) return std::to_string(bytes / kMiB) + " MiB";
  return std::to_string(bytes) + " bytes";
}

void RequireRegularFile(const std::string& path, size_t max_bytes) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw std::runtime_error(path + ": cannot open");
  if (!std::filesystem::is_regular_file(path, ec))
    throw std::runtime_error(path + ": not a regular file");
  const uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw std::runtime_error(path + ": cannot open");
  if (size > max_bytes) throw std::runtime_error(path + ": larger than " + SizeText(max_bytes));
}

std::string ReadFileBytes(const std::string& path, size_t max_bytes) {
  RequireRegularFile(path, max_bytes);
  std::error_code ec;
  const uintmax_t size = std::filesystem::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string bytes(static_cast<size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (static_cast<uintmax_t>(in.gcount()) != size)
    throw std::runtime_error(path + ": read failed (the file changed while it was read?)");
  return bytes;
}

std::string ReadFileText(const std::string& path, size_t max_bytes) {
  std::string bytes = ReadFileBytes(path, max_bytes);
  if (bytes.compare(0, 3, "BZh") == 0) return Bunzip2(path, bytes, max_bytes);
  return bytes;
}

LineReader::LineReader(std::string path, std::string text)
    : path_(std::move(path)), text_(std::move(text)) {}

bool LineReader::Next() {
  while (pos_ < text_.size()) {
    size_t end = text_.find('\n', pos_);
    if (end == std::string::npos) end = text_.size();
    const std::string_view line(text_.data() + pos_, end - pos_);
    pos_ = end + 1;
    ++line_no_;
    tokens_.clear();
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
      size_t j = i;
      while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j]))) ++j;
      if (j > i) tokens_.push_back(line.substr(i, j - i));
      i = j;
    }
    if (tokens_.empty() || tokens_[0][0] == '#') continue;
    return true;
  }
  tokens_.clear();
  return false;
}

double LineReader::Number(size_t k, const char* field) const {
  if (k >= tokens_.size()) Fail(std::string("missing field '") + field + "'");
  const std::string token(tokens_[k]);
  char* end = nullptr;
  const double v = std::strtod(token.c_str(), &end);
  if (end == token.c_str() || *end != '\0')
    Fail(std::string("field '") + field + "' is not a number: '" + token + "'");
  if (!std::isfinite(v)) Fail(std::string("field '") + field + "' is not finite: '" + token + "'");
  return v;
}

long LineReader::Integer(size_t k, const char* field) const {
  if (k >= tokens_.size()) Fail(std::string("missing field '") + field + "'");
  const std::string token(tokens_[k]);
  char* end = nullptr;
  const long v = std::strtol(token.c_str(), &end, 10);
  if (end == token.c_str() || *end != '\0' || v < 0)
    Fail(std::string("field '") + field + "' is not a non-negative integer: '" + token + "'");
  return v;
}

void LineReader::ExpectTokens(size_t n, const char* what) const {
  if (tokens_.size() != n) {
    Fail("expected " + std::to_string(n) + " fields (" + what + "), got " +
         std::to_string(tokens_.size()));
  }
}

void LineReader::Fail(const std::string& what) const {
  throw std::runtime_error(path_ + ":" + std::to_string(line_no_) + ": " + what);
}

}  // namespace strnav::text
