#include "core/progress.h"

#include <unistd.h>

#include <cmath>
#include <utility>

namespace stowsim {

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600) {
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  }
  return buf;
}

ProgressBar::ProgressBar(std::string label, std::string unit, uint64_t total, bool enabled,
                         std::FILE* out)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      enabled_(enabled),
      tty_(out != nullptr && isatty(fileno(out)) != 0),
      out_(out),
      start_(std::chrono::steady_clock::now()) {}

void ProgressBar::Reset(std::string label, uint64_t total) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (open_line_) {
    std::fputc('\n', out_);
    open_line_ = false;
  }
  label_ = std::move(label);
  total_ = total;
  done_ = 0;
  last_tenth_ = -1;
  start_ = std::chrono::steady_clock::now();
}

void ProgressBar::Update(uint64_t done, const std::string& tail) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ = done;
  DrawLocked(tail);
}

void ProgressBar::Advance(uint64_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += n;
  DrawLocked("");
}

void ProgressBar::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (open_line_) {
    std::fputc('\n', out_);
    std::fflush(out_);
    open_line_ = false;
  }
}

uint64_t ProgressBar::done() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return done_;
}

double ProgressBar::elapsed_s() const {
  std::lock_guard<std::mutex> lock(mutex_);  // Reset may move start_ on another thread
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void ProgressBar::DrawLocked(const std::string& tail) {
  if (!enabled_ || total_ == 0) return;
  const uint64_t done = done_ < total_ ? done_ : total_;
  const int tenth = static_cast<int>(10 * done / total_);
  if (!tty_ && tenth == last_tenth_ && done != total_) return;
  if (!tty_ && done == total_ && last_tenth_ == 10) return;
  last_tenth_ = tenth;
  std::string text = tail;
  if (text.empty()) {
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double rate = seconds > 0 ? done / seconds : 0;
    const double eta = rate > 0 ? (total_ - done) / rate : NAN;
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.2f %s/s  ETA %s", rate, unit_.c_str(),
                  FormatDuration(eta).c_str());
    text = buf;
  }
  constexpr int kWidth = 30;
  std::string bar(static_cast<size_t>(kWidth * done / total_), '#');
  bar.resize(kWidth, '.');
  std::fprintf(out_, "%s%s%s[%s] %llu/%llu %s  %s%s", tty_ ? "\r" : "", label_.c_str(),
               label_.empty() ? "" : " ", bar.c_str(), static_cast<unsigned long long>(done),
               static_cast<unsigned long long>(total_), unit_.c_str(), text.c_str(),
               tty_ ? "   " : "\n");
  open_line_ = tty_;
  if (tty_ && done == total_) {
    std::fputc('\n', out_);
    open_line_ = false;
  }
  std::fflush(out_);
}

}  // namespace stowsim
