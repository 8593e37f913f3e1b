#include "io/internal/content_hash.h"

#include <new>

namespace stowsim::io::internal {

Hasher::Hasher() : state_(XXH3_createState()) {
  if (!state_ || XXH3_128bits_reset(state_) != XXH_OK) throw std::bad_alloc();
}

Hasher::~Hasher() { XXH3_freeState(state_); }

void Hasher::Bytes(const void* data, size_t size) {
  if (size > 0) XXH3_128bits_update(state_, data, size);
}

void Hasher::String(const std::string& s) {
  Value<uint64_t>(s.size());
  Bytes(s.data(), s.size());
}

void Hasher::Strings(const std::vector<std::string>& v) {
  Value<uint64_t>(v.size());
  for (const std::string& s : v) String(s);
}

void Hasher::Image(const cv::Mat& image, int channels) {
  Value<int32_t>(image.rows);
  Value<int32_t>(image.cols);
  Value<int32_t>(channels);
  for (int r = 0; r < image.rows; ++r) Bytes(image.ptr(r), image.cols * image.elemSize());
}

std::string Hasher::Hex() const {
  XXH128_canonical_t canonical;
  XXH128_canonicalFromHash(&canonical, XXH3_128bits_digest(state_));
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string hex;
  for (unsigned char byte : canonical.digest) {
    hex += kDigits[byte >> 4];
    hex += kDigits[byte & 15];
  }
  return hex;
}

}  // namespace stowsim::io::internal
