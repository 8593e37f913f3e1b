// ProgressBar (core/progress.h) as a log sees it (not a terminal): a line per
// tenth of the total, the last one at the total; nothing when disabled.
#include "core/progress.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace stowsim {
namespace {

/// Everything written to `f` so far.
std::string Contents(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string text;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
  return text;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(ProgressBarTest, LogGetsOneLinePerTenthAndTheTotal) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  ProgressBar bar("generate", "episodes", 20, true, f);
  for (int i = 0; i < 20; ++i) bar.Advance();
  bar.Finish();
  const std::vector<std::string> lines = Lines(Contents(f));
  std::fclose(f);
  // done = 1 opens tenth 0, then every second episode opens the next tenth.
  ASSERT_EQ(lines.size(), 11u);
  EXPECT_EQ(lines.front().rfind("generate [#.............................] 1/20 episodes  ", 0), 0u)
      << lines.front();
  EXPECT_EQ(lines.back().rfind("generate [##############################] 20/20 episodes  ", 0), 0u)
      << lines.back();
  for (const std::string& line : lines)
    EXPECT_NE(line.find(" episodes/s  ETA "), std::string::npos);
}

TEST(ProgressBarTest, TailReplacesRateAndResetStartsOver) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  ProgressBar bar("epoch 1/2", "batches", 4, true, f);
  bar.Update(4, "loss 0.5");
  bar.Reset("epoch 2/2", 2);
  EXPECT_EQ(bar.done(), 0u);
  bar.Update(2, "loss 0.25");
  const std::vector<std::string> lines = Lines(Contents(f));
  std::fclose(f);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "epoch 1/2 [##############################] 4/4 batches  loss 0.5");
  EXPECT_EQ(lines[1], "epoch 2/2 [##############################] 2/2 batches  loss 0.25");
}

TEST(ProgressBarTest, ConcurrentAdvancesCountEveryOne) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  ProgressBar bar("", "items", 4000, true, f);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&bar] {
      for (int i = 0; i < 1000; ++i) bar.Advance();
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(bar.done(), 4000u);
  const std::vector<std::string> lines = Lines(Contents(f));
  std::fclose(f);
  ASSERT_EQ(lines.size(), 11u);
  EXPECT_EQ(lines.back().rfind("[##############################] 4000/4000 items", 0), 0u);
}

TEST(ProgressBarTest, DisabledBarPrintsNothing) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  ProgressBar bar("x", "episodes", 10, false, f);
  for (int i = 0; i < 10; ++i) bar.Advance();
  bar.Finish();
  EXPECT_EQ(Contents(f), "");
  std::fclose(f);
}

TEST(FormatDurationTest, HoursMinutesSeconds) {
  EXPECT_EQ(FormatDuration(3720), "1h02m");
  EXPECT_EQ(FormatDuration(187), "3m07s");
  EXPECT_EQ(FormatDuration(0), "0m00s");
  EXPECT_EQ(FormatDuration(-1), "?");
  EXPECT_EQ(FormatDuration(NAN), "?");
}

}  // namespace
}  // namespace stowsim
