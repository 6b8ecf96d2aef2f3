// Internal helpers of the dataset readers: the text of a file (bzip2-compressed or
// plain) and a line tokenizer whose errors name the file, the line and the field.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace strnav::text {

/// The largest text read by default (the file, or what a bzip2 file decompresses to):
/// 512 MiB.
inline constexpr size_t kMaxTextBytes = size_t{512} << 20;

/// The whole content of `path`. A file starting with the bzip2 magic "BZh" is
/// decompressed through libbz2 (all concatenated streams), piece by piece: the text
/// never grows past `max_bytes`. Throws std::runtime_error naming the path for a
/// missing file, one that is not a regular file (a link to /dev/zero), a file or a
/// decompressed text above `max_bytes` ("decompresses to more than 512 MiB"), a corrupt
/// or truncated bzip2 stream.
std::string ReadFileText(const std::string& path, size_t max_bytes = kMaxTextBytes);

/// The bytes of `path` as they are (no decompression), with the same checks: a missing
/// file, one that is not a regular file, one above `max_bytes` are errors naming it.
std::string ReadFileBytes(const std::string& path, size_t max_bytes = kMaxTextBytes);

/// Throws std::runtime_error naming the path unless it is a regular file of at most
/// `max_bytes`: "cannot open" (missing), "not a regular file" (a folder, a FIFO that
/// would block the open, a link to /dev/zero that would be read forever), "larger than
/// 512 MiB". Every reader of a file calls it before it opens the file.
void RequireRegularFile(const std::string& path, size_t max_bytes = kMaxTextBytes);

/// A size in bytes for messages: "512 MiB", "2 GiB", "1000 bytes".
std::string SizeText(size_t bytes);

/// Splits a text into whitespace-separated tokens line by line. Blank lines and
/// lines starting with '#' are skipped.
class LineReader {
 public:
  LineReader(std::string path, std::string text);

  /// Advances to the next non-blank, non-comment line; false at the end.
  bool Next();
  const std::vector<std::string_view>& tokens() const { return tokens_; }
  int line_no() const { return line_no_; }
  const std::string& path() const { return path_; }

  /// Token k as a finite double; fails naming `field` when absent or not a number.
  double Number(size_t k, const char* field) const;
  /// Token k as a non-negative integer.
  long Integer(size_t k, const char* field) const;
  /// Fails unless the line has exactly `n` tokens (`what` describes the layout).
  void ExpectTokens(size_t n, const char* what) const;

  /// Throws std::runtime_error "path:line: what".
  [[noreturn]] void Fail(const std::string& what) const;

 private:
  std::string path_;
  std::string text_;
  size_t pos_ = 0;
  int line_no_ = 0;
  std::vector<std::string_view> tokens_;
};

}  // namespace strnav::text
