// The in-order writer of generate: order, the bounded reorder window, and
// abandoning on a failure. Synchronised through waiting() (no sleeps).
#include "generator/internal/in_order_writer.h"

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace stowsim::generator::internal {
namespace {

io::Episode Numbered(size_t k) {
  io::Episode e;
  e.index = k;
  return e;
}

/// Spins until `n` workers wait for the window (the other thread gets there
/// without any action of ours, so this terminates).
void AwaitWaiting(const InOrderWriter& w, size_t n) {
  while (w.waiting() != n) std::this_thread::yield();
}

TEST(InOrderWriterTest, WritesInIndexOrderWhateverOrderEpisodesFinishIn) {
  std::vector<size_t> written;
  InOrderWriter w([&](const io::Episode& e) { written.push_back(e.index); }, 8);
  for (size_t k : {2, 0, 3, 1, 5, 4}) w.Finished(k, Numbered(k));
  EXPECT_EQ(written, (std::vector<size_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(w.max_buffered(), 3u);  // 2 and 3 waited for 1, then 1 itself
}

TEST(InOrderWriterTest, AWorkerAWindowAheadWaitsUntilTheWriterCatchesUp) {
  constexpr size_t kWindow = 3;
  std::vector<size_t> written;
  InOrderWriter w([&](const io::Episode& e) { written.push_back(e.index); }, kWindow);
  std::atomic<bool> ahead_done{false};
  // Episode 0 is slow; another worker finishes 1 .. kWindow.
  std::thread fast([&] {
    for (size_t k = 1; k <= kWindow; ++k) w.Finished(k, Numbered(k));
    ahead_done = true;
  });
  AwaitWaiting(w, 1);  // episode kWindow = 0 + window must wait
  EXPECT_FALSE(ahead_done.load());
  EXPECT_TRUE(written.empty());
  EXPECT_EQ(w.max_buffered(), kWindow - 1);  // 1 .. kWindow - 1, never more
  w.Finished(0, Numbered(0));
  fast.join();
  EXPECT_TRUE(ahead_done.load());
  EXPECT_EQ(written, (std::vector<size_t>{0, 1, 2, 3}));
  EXPECT_LE(w.max_buffered(), kWindow);  // episode 0 joined 1 .. kWindow - 1
}

TEST(InOrderWriterTest, AbandonWakesAWaitingWorkerAndDropsLaterEpisodes) {
  std::vector<size_t> written;
  InOrderWriter w([&](const io::Episode& e) { written.push_back(e.index); }, 1);
  std::thread ahead([&] { w.Finished(1, Numbered(1)); });
  AwaitWaiting(w, 1);
  w.Abandon();  // the worker of episode 0 failed
  ahead.join();
  w.Finished(0, Numbered(0));
  EXPECT_TRUE(written.empty());
}

TEST(InOrderWriterTest, AFailingWriteAbandonsAndRethrows) {
  InOrderWriter w([](const io::Episode&) { throw std::runtime_error("disk full"); }, 1);
  std::thread ahead([&] { w.Finished(1, Numbered(1)); });
  AwaitWaiting(w, 1);
  EXPECT_THROW(w.Finished(0, Numbered(0)), std::runtime_error);
  ahead.join();  // woken, not left waiting for an episode that never comes
}

TEST(InOrderWriterTest, RefusesAnEmptyWindow) {
  EXPECT_THROW(InOrderWriter([](const io::Episode&) {}, 0), std::invalid_argument);
}

}  // namespace
}  // namespace stowsim::generator::internal
