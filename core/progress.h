#pragma once
/// @file The one progress bar of stowsim, on stderr.

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <string>

namespace stowsim {

/// "1h02m" from 3720 s, "3m07s" from 187 s; "?" for a negative or non-finite value.
std::string FormatDuration(double seconds);

/// A one-line progress bar: `label [#######.......] done/total unit  tail`.
/// On a terminal it is redrawn in place; elsewhere (logs, CI, Slurm) it prints
/// a line at each tenth of the total and at the end, so a log stays readable.
/// The default tail is the rate and the ETA ("12.3 episodes/s  ETA 1m05s").
/// Update and Advance may be called from several threads.
class ProgressBar {
 public:
  /// A disabled bar prints nothing. `out` defaults to stderr.
  ProgressBar(std::string label, std::string unit, uint64_t total, bool enabled,
              std::FILE* out = stderr);

  /// Starts over: a new label and total, the clock restarted (e.g. each epoch).
  void Reset(std::string label, uint64_t total);
  /// Shows `done` of the total; a non-empty `tail` replaces the rate and ETA.
  void Update(uint64_t done, const std::string& tail = "");
  /// Adds `n` to the count and shows it.
  void Advance(uint64_t n = 1);
  /// Ends the line on a terminal (nothing otherwise); idempotent.
  void Finish();

  uint64_t done() const;
  /// Seconds since construction or the last Reset.
  double elapsed_s() const;

 private:
  void DrawLocked(const std::string& tail);

  mutable std::mutex mutex_;
  std::string label_, unit_;
  uint64_t total_ = 0, done_ = 0;
  bool enabled_ = false, tty_ = false, open_line_ = false;
  int last_tenth_ = -1;
  std::FILE* out_ = nullptr;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace stowsim
