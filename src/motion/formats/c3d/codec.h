// Number encodings of the three C3D processor types, shared by the C3D reader and writer.
// Every access goes through memcpy on bounds the caller has checked.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>

#include "headmotion/motion/formats/c3d/c3d.h"

namespace headmotion::motion::c3d_codec {

// A C3D file is made of 512-byte blocks: the header, the parameter section and the data
// start on block boundaries.
inline constexpr int64_t kBlockBytes = 512;

inline bool BigEndian(C3dProcessor p) { return p == C3dProcessor::kMips; }

inline uint16_t DecodeU16(const unsigned char* b, C3dProcessor p) {
  unsigned char c[2];
  std::memcpy(c, b, 2);
  unsigned v = BigEndian(p) ? (unsigned{c[0]} << 8) | c[1] : (unsigned{c[1]} << 8) | c[0];
  return static_cast<uint16_t>(v);
}

inline int16_t DecodeI16(const unsigned char* b, C3dProcessor p) {
  uint16_t u = DecodeU16(b, p);
  int16_t s;
  std::memcpy(&s, &u, 2);
  return s;
}

inline uint32_t Bits32(const unsigned char* b, bool big_endian) {
  unsigned char c[4];
  std::memcpy(c, b, 4);
  if (big_endian) {
    return (uint32_t{c[0]} << 24) | (uint32_t{c[1]} << 16) | (uint32_t{c[2]} << 8) | c[3];
  }
  return (uint32_t{c[3]} << 24) | (uint32_t{c[2]} << 16) | (uint32_t{c[1]} << 8) | c[0];
}

// VAX F floating point: two little-endian 16-bit words, the first holding the sign, an
// 8-bit exponent (bias 128) and the top of a 0.1f mantissa whose leading bit is implicit.
inline double DecodeVaxF(const unsigned char* b) {
  unsigned char c[4];
  std::memcpy(c, b, 4);
  uint32_t w0 = (uint32_t{c[1]} << 8) | c[0];
  uint32_t w1 = (uint32_t{c[3]} << 8) | c[2];
  uint32_t bits = (w0 << 16) | w1;
  uint32_t exponent = (bits >> 23) & 0xffu;
  bool negative = (bits >> 31) != 0;
  if (exponent == 0) {
    // Exponent 0 with the sign set is VAX's "reserved operand": no number.
    return negative ? std::nan("") : 0.0;
  }
  double mantissa = static_cast<double>((bits & 0x7fffffu) | 0x800000u);
  double value = std::ldexp(mantissa, static_cast<int>(exponent) - 128 - 24);
  return negative ? -value : value;
}

inline double DecodeF32(const unsigned char* b, C3dProcessor p) {
  if (p == C3dProcessor::kDec) return DecodeVaxF(b);
  uint32_t bits = Bits32(b, BigEndian(p));
  float f;
  std::memcpy(&f, &bits, 4);
  return static_cast<double>(f);
}

inline void EncodeU16(uint16_t v, unsigned char* out, C3dProcessor p) {
  unsigned char c[2];
  if (BigEndian(p)) {
    c[0] = static_cast<unsigned char>(v >> 8);
    c[1] = static_cast<unsigned char>(v & 0xffu);
  } else {
    c[0] = static_cast<unsigned char>(v & 0xffu);
    c[1] = static_cast<unsigned char>(v >> 8);
  }
  std::memcpy(out, c, 2);
}

inline void EncodeI16(int16_t v, unsigned char* out, C3dProcessor p) {
  uint16_t u;
  std::memcpy(&u, &v, 2);
  EncodeU16(u, out, p);
}

// Encodes `value` (rounded to single precision); false if the processor's float format
// cannot represent it (not finite, or beyond the VAX exponent range).
inline bool EncodeF32(double value, unsigned char* out, C3dProcessor p) {
  if (!std::isfinite(value)) return false;
  float f = static_cast<float>(value);
  if (!std::isfinite(f)) return false;
  unsigned char c[4];
  if (p == C3dProcessor::kDec) {
    uint32_t bits = 0;
    if (f != 0.0f) {
      int e = 0;
      double m = std::frexp(std::fabs(static_cast<double>(f)), &e);  // m in [0.5, 1)
      auto frac = static_cast<uint32_t>(std::llround((m - 0.5) * 16777216.0));
      int exponent = e + 128;
      if (frac >= 0x800000u) {
        frac = 0;
        ++exponent;
      }
      if (exponent > 255) return false;
      if (exponent >= 1) {
        bits = (static_cast<uint32_t>(exponent) << 23) | frac;
        if (f < 0.0f) bits |= 0x80000000u;
      }  // Below the VAX range: flush to zero.
    }
    uint32_t w0 = bits >> 16, w1 = bits & 0xffffu;
    c[0] = static_cast<unsigned char>(w0 & 0xffu);
    c[1] = static_cast<unsigned char>(w0 >> 8);
    c[2] = static_cast<unsigned char>(w1 & 0xffu);
    c[3] = static_cast<unsigned char>(w1 >> 8);
  } else {
    uint32_t bits;
    std::memcpy(&bits, &f, 4);
    for (int i = 0; i < 4; ++i) {
      int shift = BigEndian(p) ? 24 - 8 * i : 8 * i;
      c[i] = static_cast<unsigned char>((bits >> shift) & 0xffu);
    }
  }
  std::memcpy(out, c, 4);
  return true;
}

}  // namespace headmotion::motion::c3d_codec
