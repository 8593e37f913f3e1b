#pragma once
/// @file A background thread that reads samples and assembles batches ahead of
/// the training loop, in a fixed order (so results do not depend on timing).

#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "model/batch.h"
#include "model/plan/sample_source.h"

namespace stowsim::model::internal {

using model::PlannedSample;

class BatchLoader {
 public:
  /// Starts reading `plan` in order, `batch` samples per Batch, keeping at most
  /// `depth` batches ready.
  BatchLoader(const SampleSource& source, std::vector<PlannedSample> plan, size_t batch,
              size_t depth = 2);
  /// The same with the batch sizes given, in order (they sum to the plan's
  /// size); a size of 0 gives an empty Batch (BatchRows 0).
  BatchLoader(const SampleSource& source, std::vector<PlannedSample> plan,
              std::vector<size_t> sizes, size_t depth = 2);
  ~BatchLoader();
  BatchLoader(const BatchLoader&) = delete;
  BatchLoader& operator=(const BatchLoader&) = delete;

  /// The next batch; false after the last. Rethrows a loader exception.
  bool Next(Batch* out);

 private:
  void Run();

  const SampleSource& source_;
  std::vector<PlannedSample> plan_;
  std::vector<size_t> sizes_;
  size_t depth_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Batch> ready_;
  bool finished_ = false, stop_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace stowsim::model::internal
