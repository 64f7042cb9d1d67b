// Compact JSON text for decoded messages: what the generated codecs (export/gen_json.py) call for
// each field. A class template does the dispatch, so the generated codecs can add their message
// types to it after this header.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <type_traits>
#include <vector>

namespace glint::exporter::json {

template <class T, class Enable = void>
struct ValueWriter;

template <class T>
void writeValue(std::string& out, const T& value) {
  ValueWriter<T>::write(out, value);
}

template <class T>
struct ValueWriter<T, std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>>> {
  static void write(std::string& out, T v) { out += std::to_string(static_cast<long long>(v)); }
};

template <>
struct ValueWriter<bool> {
  static void write(std::string& out, bool v) { out += v ? "true" : "false"; }
};

template <class T>
struct ValueWriter<T, std::enable_if_t<std::is_floating_point_v<T>>> {
  static void write(std::string& out, T v) {
    if (!std::isfinite(v)) {
      out += "null";  // JSON has no NaN or infinity
      return;
    }
    char buf[32];
    // Shortest text that reads back to the same value.
    std::snprintf(buf, sizeof(buf), "%.17g", static_cast<double>(v));
    out += buf;
  }
};

inline void writeString(std::string& out, const std::string& s) {
  out += '"';
  for (unsigned char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);  // UTF-8 passes as it is
        }
    }
  }
  out += '"';
}

template <>
struct ValueWriter<std::string> {
  static void write(std::string& out, const std::string& s) { writeString(out, s); }
};

template <class T>
struct ValueWriter<std::vector<T>> {
  static void write(std::string& out, const std::vector<T>& v) {
    out += '[';
    for (std::size_t k = 0; k < v.size(); ++k) {
      if (k > 0) out += ',';
      writeValue(out, v[k]);
    }
    out += ']';
  }
};

template <class T, std::size_t N>
struct ValueWriter<T[N]> {
  static void write(std::string& out, const T (&v)[N]) {
    out += '[';
    for (std::size_t k = 0; k < N; ++k) {
      if (k > 0) out += ',';
      writeValue(out, v[k]);
    }
    out += ']';
  }
};

// An LCM boolean (lcm-gen's C++ holds it as int8_t), alone or in arrays.
inline void writeBoolean(std::string& out, int8_t v) { out += v != 0 ? "true" : "false"; }
template <class T>
void writeBoolean(std::string& out, const std::vector<T>& v) {
  out += '[';
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (k > 0) out += ',';
    writeBoolean(out, v[k]);
  }
  out += ']';
}
template <class T, std::size_t N>
void writeBoolean(std::string& out, const T (&v)[N]) {
  out += '[';
  for (std::size_t k = 0; k < N; ++k) {
    if (k > 0) out += ',';
    writeBoolean(out, v[k]);
  }
  out += ']';
}

// A byte array as one base64 string (RFC 4648, with padding).
inline void writeBase64(std::string& out, const uint8_t* data, std::size_t size) {
  static const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  out += '"';
  std::size_t k = 0;
  for (; k + 2 < size; k += 3) {
    const uint32_t n = (uint32_t{data[k]} << 16) | (uint32_t{data[k + 1]} << 8) | data[k + 2];
    out += alphabet[n >> 18], out += alphabet[(n >> 12) & 63], out += alphabet[(n >> 6) & 63], out += alphabet[n & 63];
  }
  if (k + 1 == size) {
    const uint32_t n = uint32_t{data[k]} << 16;
    out += alphabet[n >> 18], out += alphabet[(n >> 12) & 63], out += "==";
  } else if (k + 2 == size) {
    const uint32_t n = (uint32_t{data[k]} << 16) | (uint32_t{data[k + 1]} << 8);
    out += alphabet[n >> 18], out += alphabet[(n >> 12) & 63], out += alphabet[(n >> 6) & 63], out += '=';
  }
  out += '"';
}

inline void writeBytes(std::string& out, const std::vector<uint8_t>& v) { writeBase64(out, v.data(), v.size()); }
template <std::size_t N>
void writeBytes(std::string& out, const uint8_t (&v)[N]) {
  writeBase64(out, v, N);
}
// A byte array of more than one dimension: arrays of base64 strings.
template <class T>
void writeBytes(std::string& out, const std::vector<T>& v) {
  out += '[';
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (k > 0) out += ',';
    writeBytes(out, v[k]);
  }
  out += ']';
}

}  // namespace glint::exporter::json
