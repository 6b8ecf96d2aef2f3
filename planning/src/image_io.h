#pragma once
// The map images' codecs: PNG through libpng's simplified API, the Netpbm family (PBM,
// PGM, PPM, PAM; plain and raw) through libnetpbm. Private to strnav::planning (map_io.cc,
// map_render.cc).

#include <cstdint>
#include <string>
#include <vector>

namespace strnav::planning::image {

/// An 8-bit image, rows top to bottom, `channels` samples per pixel (1 grey, 2 grey +
/// alpha, 3 colour, 4 colour + alpha; colour in R, G, B order).
struct Image8 {
  int width = 0, height = 0, channels = 0;
  std::vector<uint8_t> samples;  // width * height * channels
  const uint8_t* Row(int r) const {
    return samples.data() + static_cast<size_t>(r) * width * channels;
  }
};

/// Decodes a PNG or Netpbm file. Throws std::runtime_error "<path>: <why>": not found,
/// neither format, truncated or malformed, more than 8 bits per sample, more than
/// `max_pixels` pixels (checked on the header, before any pixel is allocated).
Image8 Decode(const std::string& path, long long max_pixels);

/// A PNG of `channels` (1 grey, 3 colour) 8-bit samples per pixel, rows `stride` bytes
/// apart; `bgr` says a colour image's samples are in B, G, R order.
std::string EncodePng(const uint8_t* samples, int width, int height, int channels, size_t stride,
                      bool bgr = false);

/// A raw PGM (P5, maxval 255) of one 8-bit sample per pixel, rows `stride` bytes apart.
std::string EncodePgm(const uint8_t* samples, int width, int height, size_t stride);

}  // namespace strnav::planning::image
