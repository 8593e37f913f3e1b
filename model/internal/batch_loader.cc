#include "model/internal/batch_loader.h"

#include <algorithm>

namespace stowsim::model::internal {

BatchLoader::BatchLoader(const SampleSource& source, std::vector<PlannedSample> plan, size_t batch,
                         size_t depth)
    : source_(source), plan_(std::move(plan)), batch_(batch), depth_(depth) {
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
    for (size_t start = 0; start < plan_.size(); start += batch_) {
      std::vector<VoxelSample> samples;
      std::vector<SampleAugment> augment;
      for (size_t i = start; i < std::min(plan_.size(), start + batch_); ++i) {
        samples.push_back(source_.Get(plan_[i].index));
        augment.push_back(plan_[i].augment);
      }
      Batch b = MakeBatch(samples, augment);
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
