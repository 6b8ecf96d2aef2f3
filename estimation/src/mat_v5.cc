#include "strnav/estimation/mat_v5.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "strnav/common/text_lines.h"

namespace strnav::estimation {
namespace {

// Data types (MAT-File Format, Table 1-1) and array classes (Table 1-3).
enum : std::uint32_t {
  miINT8 = 1,
  miUINT8 = 2,
  miINT16 = 3,
  miUINT16 = 4,
  miINT32 = 5,
  miUINT32 = 6,
  miSINGLE = 7,
  miDOUBLE = 9,
  miINT64 = 12,
  miUINT64 = 13,
  miMATRIX = 14,
  miCOMPRESSED = 15,
};
constexpr std::uint32_t kComplexFlag = 0x0800;
constexpr std::uint32_t kFirstNumericClass = 6;  // mxDOUBLE_CLASS
constexpr std::uint32_t kLastNumericClass = 15;  // mxUINT64_CLASS

class Cursor {
 public:
  Cursor(const std::string& path, const std::string& bytes, bool swap)
      : path_(path), bytes_(bytes), swap_(swap) {}

  [[noreturn]] void Fail(size_t offset, const std::string& what) const {
    throw std::runtime_error(path_ + ": byte " + std::to_string(offset) + ": " + what);
  }
  void Need(size_t offset, size_t n, const std::string& what) const {
    if (offset + n > bytes_.size() || offset + n < offset)
      Fail(offset, "truncated file (" + what + " needs " + std::to_string(n) + " bytes)");
  }
  template <typename T>
  T Read(size_t offset) const {
    Need(offset, sizeof(T), "a value");
    unsigned char b[sizeof(T)];
    std::memcpy(b, bytes_.data() + offset, sizeof(T));
    if (swap_) {
      for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
    }
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
  }

  // A data element's tag at `offset`: its type, its byte count, where its data start
  // and where the next element starts (8-byte aligned; small elements take 8 bytes).
  struct Element {
    std::uint32_t type;
    std::uint32_t bytes;
    size_t data;
    size_t next;
  };
  Element Tag(size_t offset, const std::string& what) const {
    Need(offset, 8, what);
    const std::uint32_t word = Read<std::uint32_t>(offset);
    if (word >> 16) {  // small data element: bytes in the upper half, data in 4 bytes
      if ((word >> 16) > 4) {
        Fail(offset, what + ": a small data element of " + std::to_string(word >> 16) +
                         " bytes (at most 4)");
      }
      return {word & 0xffff, word >> 16, offset + 4, offset + 8};
    }
    const std::uint32_t n = Read<std::uint32_t>(offset + 4);
    Element e{word, n, offset + 8, offset + 8 + ((static_cast<size_t>(n) + 7) / 8) * 8};
    Need(e.data, n, what);
    return e;
  }

  // The element's values converted to double.
  std::vector<double> Numbers(const Element& e, const std::string& what) const {
    size_t size = 0;
    switch (e.type) {
      case miINT8:
      case miUINT8:
        size = 1;
        break;
      case miINT16:
      case miUINT16:
        size = 2;
        break;
      case miINT32:
      case miUINT32:
      case miSINGLE:
        size = 4;
        break;
      case miDOUBLE:
      case miINT64:
      case miUINT64:
        size = 8;
        break;
      default:
        Fail(e.data, what + ": data type " + std::to_string(e.type) + " is not numeric");
    }
    if (e.bytes % size) Fail(e.data, what + ": byte count not a multiple of the value size");
    std::vector<double> v(e.bytes / size);
    for (size_t i = 0; i < v.size(); ++i) {
      const size_t o = e.data + i * size;
      switch (e.type) {
        case miINT8:
          v[i] = Read<std::int8_t>(o);
          break;
        case miUINT8:
          v[i] = Read<std::uint8_t>(o);
          break;
        case miINT16:
          v[i] = Read<std::int16_t>(o);
          break;
        case miUINT16:
          v[i] = Read<std::uint16_t>(o);
          break;
        case miINT32:
          v[i] = Read<std::int32_t>(o);
          break;
        case miUINT32:
          v[i] = Read<std::uint32_t>(o);
          break;
        case miSINGLE:
          v[i] = Read<float>(o);
          break;
        case miDOUBLE:
          v[i] = Read<double>(o);
          break;
        case miINT64:
          v[i] = static_cast<double>(Read<std::int64_t>(o));
          break;
        default:
          v[i] = static_cast<double>(Read<std::uint64_t>(o));
          break;
      }
    }
    return v;
  }

  size_t size() const { return bytes_.size(); }
  const char* data() const { return bytes_.data(); }

 private:
  const std::string& path_;
  const std::string& bytes_;
  bool swap_;
};

}  // namespace

MatFile ReadMatV5(const std::string& path) {
  // A regular file of at most text::kMaxTextBytes (a link to /dev/zero is refused).
  const std::string bytes = text::ReadFileBytes(path);
  if (bytes.size() < 128) throw std::runtime_error(path + ": shorter than a MAT v5 header");
  const bool swap = bytes[126] == 'M' && bytes[127] == 'I';
  if (!swap && !(bytes[126] == 'I' && bytes[127] == 'M'))
    throw std::runtime_error(path + ": not a MAT v5 file (no 'IM' endian indicator)");
  const Cursor c(path, bytes, swap);
  if (c.Read<std::uint16_t>(124) != 0x0100)
    throw std::runtime_error(path + ": MAT version is not 0x0100");
  MatFile file;
  file.header_text = bytes.substr(0, 116);
  file.header_text.erase(file.header_text.find_last_not_of(" \0", std::string::npos, 2) + 1);

  size_t offset = 128;
  int index = 0;
  while (offset < c.size()) {
    const std::string what = "variable #" + std::to_string(++index);
    const Cursor::Element top = c.Tag(offset, what);
    if (top.type == miCOMPRESSED)
      c.Fail(offset, what + " is compressed (MAT -v7); save with -v6 to read it here");
    if (top.type != miMATRIX) {
      file.skipped.push_back(what + ": element of type " + std::to_string(top.type));
      offset = top.next;
      continue;
    }
    // Array flags, dimensions, name, real part (Figure 1-6 of the format).
    const Cursor::Element flags = c.Tag(top.data, what + " array flags");
    if (flags.type != miUINT32 || flags.bytes != 8) c.Fail(flags.data, what + ": bad array flags");
    const std::uint32_t flag_word = c.Read<std::uint32_t>(flags.data);
    const std::uint32_t cls = flag_word & 0xff;
    const Cursor::Element dims_e = c.Tag(flags.next, what + " dimensions");
    const std::vector<double> dims = c.Numbers(dims_e, what + " dimensions");
    const Cursor::Element name_e = c.Tag(dims_e.next, what + " name");
    const std::string name(c.data() + name_e.data, name_e.bytes);
    const std::string label = "variable '" + name + "'";
    if (cls < kFirstNumericClass || cls > kLastNumericClass) {
      file.skipped.push_back(label + ": class " + std::to_string(cls) + " is not numeric");
    } else if (flag_word & kComplexFlag) {
      file.skipped.push_back(label + ": complex");
    } else if (dims.size() != 2) {
      file.skipped.push_back(label + ": " + std::to_string(dims.size()) + " dimensions");
    } else {
      const Cursor::Element real = c.Tag(name_e.next, label + " real part");
      for (const double d : dims) {
        if (!(d >= 0.0 && d <= std::numeric_limits<int>::max()) || d != std::floor(d)) {
          c.Fail(dims_e.data, label + ": dimension " + std::to_string(d) +
                                  " is not an integer within [0, 2^31 - 1]");
        }
      }
      MatMatrix m;
      m.rows = static_cast<int>(dims[0]);
      m.cols = static_cast<int>(dims[1]);
      m.data = c.Numbers(real, label);
      if (m.rows < 0 || m.cols < 0 ||
          m.data.size() != static_cast<size_t>(m.rows) * static_cast<size_t>(m.cols)) {
        c.Fail(real.data, label + ": " + std::to_string(m.data.size()) + " values for a " +
                              std::to_string(m.rows) + "x" + std::to_string(m.cols) + " matrix");
      }
      if (real.next > top.next) c.Fail(real.data, label + ": data run past the array's end");
      file.matrices[name] = std::move(m);
    }
    offset = top.next;
  }
  return file;
}

const MatMatrix& MatVariable(const MatFile& file, const std::string& name,
                             const std::string& path) {
  const auto it = file.matrices.find(name);
  if (it == file.matrices.end()) {
    std::string have;
    for (const auto& [k, v] : file.matrices) have += (have.empty() ? "" : ", ") + k;
    throw std::runtime_error(path + ": no numeric variable '" + name + "' (has: " + have + ")");
  }
  return it->second;
}

}  // namespace strnav::estimation
