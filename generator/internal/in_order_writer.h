#pragma once
/// @file Hands a shard's episodes to its writer in index order, with a bounded
/// reorder window.
///
/// Workers finish episodes out of order. A finished episode waits only for the
/// earlier ones, and one worker at a time writes whatever is ready while the
/// others go on generating, so memory holds the episodes in flight rather than
/// the whole shard. A worker whose episode is `window` or more places past the
/// next one to write waits until the writer catches up: without that bound one
/// slow episode let the other workers pile any number of finished episodes up
/// behind it (about 18 MB each for high_clutter).

#include <condition_variable>
#include <cstddef>
#include <functional>
#include <map>
#include <mutex>

#include "io/episode.h"

namespace stowsim::generator::internal {

class InOrderWriter {
 public:
  /// `write` is called once per episode, in index order 0, 1, ..., on the
  /// worker that writes. `window` >= 1.
  InOrderWriter(std::function<void(const io::Episode&)> write, size_t window);

  /// Episode k is finished: buffers it (so at most `window` are ever buffered),
  /// waiting first while k >= next + window;
  /// then writes it and every following ready one unless another worker is
  /// writing. After Abandon() it returns at once, dropping the episode. A write
  /// that throws abandons the writer and rethrows.
  void Finished(size_t k, io::Episode episode);

  /// Wakes every waiting worker and makes Finished drop episodes from now on:
  /// call it when a worker fails, so no one waits for an episode that will
  /// never come.
  void Abandon();

  /// Wall seconds spent writing (call after the workers have joined).
  double seconds() const { return seconds_; }
  /// Most episodes buffered at once (finished, not yet written).
  size_t max_buffered() const;
  /// Workers waiting for the window right now (for tests).
  size_t waiting() const;

 private:
  std::function<void(const io::Episode&)> write_;
  size_t window_;
  mutable std::mutex mutex_;
  std::condition_variable advanced_;
  std::map<size_t, io::Episode> ready_;
  size_t next_ = 0;
  bool writing_ = false;
  bool abandoned_ = false;
  size_t waiting_ = 0;
  size_t max_buffered_ = 0;
  double seconds_ = 0;
};

}  // namespace stowsim::generator::internal
