// Lossless 16-bit depth coding: MED prediction and adaptive Golomb-Rice codes
// (depth_codec.hpp).
#include "rgbdflow/tsdf/depth_codec.hpp"

#include <algorithm>
#include <bit>
#include <cstdlib>
#include <stdexcept>

namespace rgbdflow::vdb {

namespace {

constexpr int kRawBits = 17;   ///< bits of a mapped residual (0 .. 2 * 65535)
constexpr int kEscape = 24;    ///< a unary part this long is followed by the residual's raw bits
constexpr int kContexts = 18;  ///< gradient bit lengths 0 .. 17

/// Running mean of the mapped residuals of one context, times 2^kShift (an exponential
/// average over about 2^kShift pixels: A / N of LOCO-I with N fixed at 2^kShift).
constexpr int kShift = 4;
struct Context {
  std::uint32_t a = 4u << kShift;
};

/// k = floor(log2(mean)), the Golomb-Rice parameter of a geometric source of that mean
/// (Eq. (8) of LOCO-I, k = min{k : N 2^k >= A}, within one).
inline int rice_k(const Context& c) {
  const int w = static_cast<int>(std::bit_width(c.a >> kShift));
  return std::min(kRawBits, std::max(0, w - 1));
}

inline void update(Context& c, std::uint32_t m) { c.a += m - (c.a >> kShift); }

/// Median edge detector (Eq. (2) of LOCO-I): a left, b above, c upper left.
inline int predict(int a, int b, int c) {
  const int lo = std::min(a, b), hi = std::max(a, b);
  if (c >= hi) return lo;
  if (c <= lo) return hi;
  return a + b - c;
}

inline int context_of(int a, int b, int c) {
  const auto g = static_cast<unsigned>(std::abs(a - c) + std::abs(b - c));
  return std::min(kContexts - 1, static_cast<int>(std::bit_width(g)));
}

/// Residual e in [-65535, 65535] -> 0, -1 -> 1, 1 -> 2, ...
inline std::uint32_t zigzag(int e) {
  return e >= 0 ? 2 * static_cast<std::uint32_t>(e) : 2 * static_cast<std::uint32_t>(-e) - 1;
}
inline int unzigzag(std::uint32_t m) {
  return (m & 1) ? -static_cast<int>((m + 1) >> 1) : static_cast<int>(m >> 1);
}

/// The neighbours of (u, v): the row above is `up` (nullptr on the first row).
inline void neighbours(const std::uint16_t* row, const std::uint16_t* up, int u, int& a, int& b, int& c) {
  if (!up) {
    a = b = c = u > 0 ? row[u - 1] : 0;
  } else if (u == 0) {
    a = b = c = up[0];
  } else {
    a = row[u - 1];
    b = up[u];
    c = up[u - 1];
  }
}

}  // namespace

std::vector<std::uint8_t> encode_depth16(const cv::Mat& depth16) {
  if (depth16.type() != CV_16UC1) throw std::invalid_argument("encode_depth16: expected a CV_16UC1 image");
  const int W = depth16.cols, H = depth16.rows;
  // At most kEscape + kRawBits bits per pixel, and one 64-bit word of slack.
  std::vector<std::uint8_t> out(
      static_cast<std::size_t>(W) * static_cast<std::size_t>(H) * ((kEscape + kRawBits + 7) / 8) + 16);
  std::uint8_t* p = out.data();
  std::uint64_t acc = 0;
  int bits = 0;
  const auto put = [&](std::uint64_t value, int n) {  // n <= 32, bits < 32 on entry
    acc |= value << bits;
    bits += n;
    if (bits >= 32) {
      for (int i = 0; i < 4; ++i) *p++ = static_cast<std::uint8_t>(acc >> (8 * i));  // LSB first
      acc >>= 32;
      bits -= 32;
    }
  };
  Context ctx[kContexts];
  for (int v = 0; v < H; ++v) {
    const std::uint16_t* row = depth16.ptr<std::uint16_t>(v);
    const std::uint16_t* up = v > 0 ? depth16.ptr<std::uint16_t>(v - 1) : nullptr;
    for (int u = 0; u < W; ++u) {
      int a, b, c;
      neighbours(row, up, u, a, b, c);
      if (a == b && b == c) {
        // Run mode: the pixels from here equal to a (Elias gamma of run + 1), then the
        // one that ends the run in regular mode.
        int run = 0;
        while (u + run < W && row[u + run] == a) ++run;
        const auto n = static_cast<std::uint32_t>(run + 1);
        const int nb = static_cast<int>(std::bit_width(n)) - 1;
        put((std::uint64_t{1} << nb) - 1, nb + 1);  // nb ones, a zero
        put(n & ((std::uint32_t{1} << nb) - 1), nb);
        u += run;
        if (u == W) break;
        neighbours(row, up, u, a, b, c);
      }
      Context& cx = ctx[context_of(a, b, c)];
      const int k = rice_k(cx);
      const std::uint32_t m = zigzag(static_cast<int>(row[u]) - predict(a, b, c));
      const std::uint32_t q = m >> k;
      if (q < kEscape) {
        put((std::uint64_t{1} << q) - 1, static_cast<int>(q) + 1);  // q ones, a zero
        put(m & ((std::uint32_t{1} << k) - 1), k);
      } else {
        put((std::uint64_t{1} << kEscape) - 1, kEscape);
        put(m, kRawBits);
      }
      update(cx, m);
    }
  }
  while (bits > 0) {
    *p++ = static_cast<std::uint8_t>(acc);
    acc >>= 8;
    bits -= 8;
  }
  out.resize(static_cast<std::size_t>(p - out.data()));
  out.shrink_to_fit();
  return out;
}

cv::Mat decode_depth16(const std::vector<std::uint8_t>& bytes, cv::Size size) {
  cv::Mat out(size, CV_16UC1);
  const std::uint8_t* p = bytes.data();
  const std::uint8_t* const end = p + bytes.size();
  std::uint64_t buf = 0;
  int bits = 0;             // valid bits in buf
  std::size_t padding = 0;  // zero bytes read past the end
  const auto refill = [&] {
    if (end - p >= 8) {  // whole bytes up to 63 bits, LSB first
      std::uint64_t word = 0;
      for (int i = 0; i < 8; ++i) word |= static_cast<std::uint64_t>(p[i]) << (8 * i);
      const int n = (63 - bits) >> 3;
      buf |= (n == 8 ? word : word & ((std::uint64_t{1} << (8 * n)) - 1)) << bits;
      p += n;
      bits += 8 * n;
      return;
    }
    while (bits <= 56) {
      std::uint64_t byte = 0;
      if (p < end) {
        byte = *p++;
      } else {
        ++padding;
      }
      buf |= byte << bits;
      bits += 8;
    }
  };
  const auto take = [&](int n) {
    buf >>= n;
    bits -= n;
  };
  Context ctx[kContexts];
  for (int v = 0; v < size.height; ++v) {
    std::uint16_t* row = out.ptr<std::uint16_t>(v);
    const std::uint16_t* up = v > 0 ? out.ptr<std::uint16_t>(v - 1) : nullptr;
    for (int u = 0; u < size.width; ++u) {
      int a, b, c;
      neighbours(row, up, u, a, b, c);
      if (a == b && b == c) {
        if (bits < kEscape + kRawBits) refill();
        const int nb = std::countr_one(buf);
        if (nb > 16) throw std::runtime_error("decode_depth16: the bytes are not an encoded image");
        take(nb + 1);
        const auto n = static_cast<int>((std::uint64_t{1} << nb) | (buf & ((std::uint64_t{1} << nb) - 1)));
        take(nb);
        const int run = n - 1;
        if (run > size.width - u)
          throw std::runtime_error("decode_depth16: the bytes are not an encoded image");
        std::fill(row + u, row + u + run, static_cast<std::uint16_t>(a));
        u += run;
        if (u == size.width) break;
        neighbours(row, up, u, a, b, c);
      }
      Context& cx = ctx[context_of(a, b, c)];
      const int k = rice_k(cx);
      if (bits < kEscape + kRawBits) refill();
      const int q = std::countr_one(buf);
      std::uint32_t m;
      if (q < kEscape) {
        take(q + 1);
        m = (static_cast<std::uint32_t>(q) << k) |
            static_cast<std::uint32_t>(buf & ((std::uint64_t{1} << k) - 1));
        take(k);
      } else {
        take(kEscape);
        m = static_cast<std::uint32_t>(buf & ((std::uint64_t{1} << kRawBits) - 1));
        take(kRawBits);
      }
      const int x = predict(a, b, c) + unzigzag(m);
      if (x < 0 || x > 65535) throw std::runtime_error("decode_depth16: the bytes are not an encoded image");
      row[u] = static_cast<std::uint16_t>(x);
      update(cx, m);
    }
  }
  // Bits consumed past the end of the bytes: the stream was cut short.
  if (8 * padding > static_cast<std::size_t>(bits))
    throw std::runtime_error("decode_depth16: the bytes end before the image does");
  return out;
}

}  // namespace rgbdflow::vdb
