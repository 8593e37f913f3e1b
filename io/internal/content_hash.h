#pragma once
/// @file The byte stream behind an episode's content hash (docs/dataset.md,
/// "Content hash"): XXH3-128 over little-endian values, strings and arrays
/// carrying their length first so the stream parses back uniquely.

#include <xxhash.h>

#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include <opencv2/core.hpp>

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "the content-hash byte stream is defined little-endian; add byte swapping");

namespace stowsim::io::internal {

/// XXH3-128 (seed 0) over a little-endian byte stream.
class Hasher {
 public:
  Hasher();
  ~Hasher();
  Hasher(const Hasher&) = delete;
  Hasher& operator=(const Hasher&) = delete;

  void Bytes(const void* data, size_t size);
  /// One number in its own width.
  template <typename T>
  void Value(T v) {
    static_assert(std::is_arithmetic_v<T>);
    Bytes(&v, sizeof(v));
  }
  /// The byte length as uint64, then the bytes.
  void String(const std::string& s);
  /// The count as uint64, then each string.
  void Strings(const std::vector<std::string>& v);
  /// The element count as uint64, then the elements.
  template <typename T>
  void Array(const T* v, size_t n) {
    static_assert(std::is_arithmetic_v<T>);
    Value<uint64_t>(n);
    Bytes(v, n * sizeof(T));
  }
  /// rows, cols, channels (int32 each), then the pixels row by row.
  void Image(const cv::Mat& image, int channels);
  /// The digest as 32 lowercase hex digits of its canonical (big-endian) form.
  std::string Hex() const;

 private:
  XXH3_state_t* state_;
};

}  // namespace stowsim::io::internal
