#include "image_io.h"
#include "strnav/common/text_lines.h"

#include <png.h>

#include <csetjmp>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <stdexcept>

#include <fmt/format.h>

extern "C" {
#include <netpbm/pam.h>
#include <netpbm/pgm.h>
}

namespace strnav::planning::image {
namespace {

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw std::runtime_error(path + ": " + what);
}

std::string TooLarge(long long w, long long h, long long max_pixels) {
  return fmt::format("{} x {} pixels: at most {} cells are read", w, h, max_pixels);
}

bool TooMany(long long w, long long h, long long max_pixels) {
  return w < 1 || h < 1 || w > max_pixels / h;
}

Image8 DecodePng(const std::string& path, long long max_pixels) {
  png_image im;
  std::memset(&im, 0, sizeof(im));
  im.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_file(&im, path.c_str()) == 0) {
    const std::string why = im.message;
    png_image_free(&im);
    Fail(path, "cannot decode the image (" + why + ")");
  }
  if ((im.format & PNG_FORMAT_FLAG_LINEAR) != 0) {
    png_image_free(&im);
    Fail(path, "only 8-bit images are supported");
  }
  if (TooMany(im.width, im.height, max_pixels)) {
    png_image_free(&im);
    Fail(path, TooLarge(im.width, im.height, max_pixels));
  }
  im.format &= PNG_FORMAT_FLAG_COLOR | PNG_FORMAT_FLAG_ALPHA;  // palettes expand, 8 bits
  Image8 out;
  out.width = static_cast<int>(im.width);
  out.height = static_cast<int>(im.height);
  out.channels = static_cast<int>(PNG_IMAGE_SAMPLE_CHANNELS(im.format));
  out.samples.resize(PNG_IMAGE_SIZE(im));
  if (png_image_finish_read(&im, nullptr, out.samples.data(), 0, nullptr) == 0) {
    const std::string why = im.message;
    png_image_free(&im);
    Fail(path, "cannot decode the image (" + why + ")");
  }
  return out;
}

// libnetpbm reports errors through a message hook and a longjmp to the caller's jmp_buf;
// both are process-wide, so one decode or encode runs at a time.
std::mutex netpbm_mutex;
char netpbm_error[512];

extern "C" void KeepNetpbmError(const char* msg) {
  std::snprintf(netpbm_error, sizeof(netpbm_error), "%s", msg);
}
extern "C" void DropNetpbmMessage(const char*) {}

void InitNetpbm() {
  static std::once_flag once;
  std::call_once(once, [] {
    pm_init("strnav", 0);
    pm_setusererrormsgfn(KeepNetpbmError);
    pm_setusermessagefn(DropNetpbmMessage);
  });
}

// The state of one Netpbm read: plain data only, as a longjmp crosses the reader.
struct PamRead {
  struct pam pam;
  tuple* row = nullptr;
  uint8_t* samples = nullptr;   // malloc'd, width * height * depth
  jmp_buf* previous = nullptr;  // the handler before this read's
  long long max_pixels = 0;
  bool too_large = false, too_deep = false;
};

// The struct's size up to its tuple type, as libnetpbm's PAM_STRUCT_SIZE(tuple_type) says,
// without the macro's member access through a null pointer (undefined behaviour).
constexpr int kPamSize =
    static_cast<int>(offsetof(struct pam, tuple_type) + sizeof(pam::tuple_type));

// Reads the header, then every row into r->samples (scaled to 0..255). False when
// libnetpbm failed (netpbm_error says why) or the image is refused (r's flags).
bool ReadPam(FILE* f, PamRead* r) {
  jmp_buf jump;
  if (setjmp(jump) != 0) {
    pm_setjmpbuf(r->previous);
    if (r->row != nullptr) pnm_freepamrow(r->row);
    r->row = nullptr;
    return false;
  }
  pm_setjmpbufsave(&jump, &r->previous);
  pnm_readpaminit(f, &r->pam, kPamSize);
  const struct pam& p = r->pam;
  if (TooMany(p.width, p.height, r->max_pixels) || p.depth < 1 || p.depth > 4) {
    r->too_large = true;
  } else if (p.maxval < 1 || p.maxval > 255) {
    r->too_deep = true;
  }
  if (r->too_large || r->too_deep) {
    pm_setjmpbuf(r->previous);
    return false;
  }
  const size_t n = static_cast<size_t>(p.width) * p.height * p.depth;
  r->samples = static_cast<uint8_t*>(std::malloc(n));
  if (r->samples == nullptr) pm_error("out of memory for %zu samples", n);
  r->row = pnm_allocpamrow(&r->pam);
  uint8_t* out = r->samples;
  for (int y = 0; y < p.height; ++y) {
    pnm_readpamrow(&r->pam, r->row);
    for (int x = 0; x < p.width; ++x) {
      for (unsigned k = 0; k < p.depth; ++k) {
        *out++ = static_cast<uint8_t>((r->row[x][k] * 255 + p.maxval / 2) / p.maxval);
      }
    }
  }
  pnm_freepamrow(r->row);
  r->row = nullptr;
  pm_setjmpbuf(r->previous);
  return true;
}

Image8 DecodeNetpbm(const std::string& path, long long max_pixels) {
  std::lock_guard<std::mutex> lock(netpbm_mutex);
  InitNetpbm();
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "rb"), std::fclose);
  if (!f) Fail(path, "cannot open");
  PamRead r;
  std::memset(&r.pam, 0, sizeof(r.pam));
  r.max_pixels = max_pixels;
  netpbm_error[0] = '\0';
  const bool ok = ReadPam(f.get(), &r);
  std::unique_ptr<uint8_t, void (*)(void*)> samples(r.samples, std::free);
  if (r.too_large) {
    if (r.pam.depth < 1 || r.pam.depth > 4) {
      Fail(path, fmt::format("{} samples per pixel: 1 to 4 are read", r.pam.depth));
    }
    Fail(path, TooLarge(r.pam.width, r.pam.height, max_pixels));
  }
  if (r.too_deep) Fail(path, "only 8-bit images are supported");
  if (!ok) Fail(path, std::string("cannot decode the image (") + netpbm_error + ")");
  Image8 out;
  out.width = r.pam.width;
  out.height = r.pam.height;
  out.channels = static_cast<int>(r.pam.depth);
  out.samples.assign(r.samples,
                     r.samples + static_cast<size_t>(out.width) * out.height * out.channels);
  return out;
}

}  // namespace

Image8 Decode(const std::string& path, long long max_pixels) {
  text::RequireRegularFile(path);
  unsigned char magic[8] = {};
  {
    std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "rb"), std::fclose);
    if (!f) Fail(path, "cannot open");
    const size_t n = std::fread(magic, 1, sizeof(magic), f.get());
    if (n == sizeof(magic) && png_sig_cmp(magic, 0, sizeof(magic)) == 0) {
      f.reset();
      return DecodePng(path, max_pixels);
    }
    if (n < 2 || magic[0] != 'P' || magic[1] < '1' || magic[1] > '7') {
      Fail(path, "cannot decode the image (neither PNG nor PBM/PGM/PPM/PAM)");
    }
  }
  return DecodeNetpbm(path, max_pixels);
}

std::string EncodePng(const uint8_t* samples, int width, int height, int channels, size_t stride,
                      bool bgr) {
  png_image im;
  std::memset(&im, 0, sizeof(im));
  im.version = PNG_IMAGE_VERSION;
  im.width = static_cast<png_uint_32>(width);
  im.height = static_cast<png_uint_32>(height);
  im.format = channels == 1 ? PNG_FORMAT_GRAY : bgr ? PNG_FORMAT_BGR : PNG_FORMAT_RGB;
  const auto row_stride = static_cast<png_int_32>(stride);  // 8-bit: samples = bytes
  png_alloc_size_t bytes = 0;
  if (png_image_write_to_memory(&im, nullptr, &bytes, 0, samples, row_stride, nullptr) == 0) {
    throw std::runtime_error(std::string("cannot encode the PNG (") + im.message + ")");
  }
  std::string out(bytes, '\0');
  if (png_image_write_to_memory(&im, out.data(), &bytes, 0, samples, row_stride, nullptr) == 0) {
    throw std::runtime_error(std::string("cannot encode the PNG (") + im.message + ")");
  }
  out.resize(bytes);
  return out;
}

std::string EncodePgm(const uint8_t* samples, int width, int height, size_t stride) {
  std::lock_guard<std::mutex> lock(netpbm_mutex);
  InitNetpbm();
  char* buffer = nullptr;
  size_t size = 0;
  FILE* f = open_memstream(&buffer, &size);
  if (f == nullptr) throw std::runtime_error("cannot encode the PGM (open_memstream failed)");
  std::vector<gray> row(static_cast<size_t>(width));
  pgm_writepgminit(f, width, height, 255, 0);
  for (int y = 0; y < height; ++y) {
    const uint8_t* src = samples + static_cast<size_t>(y) * stride;
    for (int x = 0; x < width; ++x) row[x] = src[x];
    pgm_writepgmrow(f, row.data(), width, 255, 0);
  }
  const bool ok = std::fflush(f) == 0 && std::ferror(f) == 0;
  std::fclose(f);
  std::string out(buffer, size);
  std::free(buffer);
  if (!ok) throw std::runtime_error("cannot encode the PGM (write failed)");
  return out;
}

}  // namespace strnav::planning::image
