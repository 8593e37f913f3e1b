#include "generator/internal/in_order_writer.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <utility>

namespace stowsim::generator::internal {

InOrderWriter::InOrderWriter(std::function<void(const io::Episode&)> write, size_t window)
    : write_(std::move(write)), window_(window) {
  if (window_ < 1) throw std::invalid_argument("InOrderWriter: window must be >= 1");
}

void InOrderWriter::Finished(size_t k, io::Episode episode) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (k >= next_ + window_) {
    ++waiting_;
    advanced_.wait(lock, [&] { return abandoned_ || k < next_ + window_; });
    --waiting_;
  }
  if (abandoned_) return;
  ready_.emplace(k, std::move(episode));
  max_buffered_ = std::max(max_buffered_, ready_.size());
  if (writing_) return;  // that worker writes this one too, once its turn comes
  writing_ = true;
  try {
    while (!ready_.empty() && ready_.begin()->first == next_) {
      const io::Episode e = std::move(ready_.begin()->second);
      ready_.erase(ready_.begin());
      lock.unlock();
      const auto start = std::chrono::steady_clock::now();
      write_(e);
      seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      lock.lock();
      ++next_;
      advanced_.notify_all();
    }
  } catch (...) {
    if (!lock.owns_lock()) lock.lock();
    writing_ = false;
    abandoned_ = true;
    advanced_.notify_all();
    throw;
  }
  writing_ = false;
}

void InOrderWriter::Abandon() {
  std::lock_guard<std::mutex> lock(mutex_);
  abandoned_ = true;
  advanced_.notify_all();
}

size_t InOrderWriter::max_buffered() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return max_buffered_;
}

size_t InOrderWriter::waiting() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return waiting_;
}

}  // namespace stowsim::generator::internal
