#include "model/internal/batch_loader.h"

#include <algorithm>
#include <stdexcept>

namespace stowsim::model::internal {

namespace {

std::vector<size_t> EqualSizes(size_t n, size_t batch) {
  std::vector<size_t> sizes;
  for (size_t start = 0; start < n; start += batch) sizes.push_back(std::min(batch, n - start));
  return sizes;
}

}  // namespace

BatchLoader::BatchLoader(const SampleSource& source, std::vector<PlannedSample> plan, size_t batch,
                         size_t depth)
    : BatchLoader(source, plan, EqualSizes(plan.size(), batch), depth) {}

BatchLoader::BatchLoader(const SampleSource& source, std::vector<PlannedSample> plan,
                         std::vector<size_t> sizes, size_t depth)
    : source_(source), plan_(std::move(plan)), sizes_(std::move(sizes)), depth_(depth) {
  size_t total = 0;
  for (size_t s : sizes_) total += s;
  if (total != plan_.size())
    throw std::invalid_argument("BatchLoader: sizes do not sum to the plan");
  thread_ = std::thread([this] { Run(); });
}

BatchLoader::~BatchLoader() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void BatchLoader::Run() {
  try {
    size_t start = 0;
    for (size_t size : sizes_) {
      std::vector<VoxelSample> samples;
      std::vector<SampleAugment> augment;
      for (size_t i = start; i < start + size; ++i) {
        samples.push_back(source_.Get(plan_[i].index));
        augment.push_back(plan_[i].augment);
      }
      start += size;
      Batch b = size > 0 ? MakeBatch(samples, augment) : Batch{};
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [&] { return stop_ || ready_.size() < depth_; });
      if (stop_) return;
      ready_.push_back(std::move(b));
      cv_.notify_all();
    }
  } catch (...) {
    std::lock_guard<std::mutex> lock(mutex_);
    error_ = std::current_exception();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  finished_ = true;
  cv_.notify_all();
}

bool BatchLoader::Next(Batch* out) {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [&] { return !ready_.empty() || finished_; });
  if (!ready_.empty()) {
    *out = std::move(ready_.front());
    ready_.pop_front();
    cv_.notify_all();
    return true;
  }
  if (error_) std::rethrow_exception(error_);
  return false;
}

}  // namespace stowsim::model::internal
