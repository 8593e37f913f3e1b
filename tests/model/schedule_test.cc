// The learning-rate schedules and the stopping rule (model/schedule.h) on
// synthetic validation-loss curves: pure functions of the history.
#include "model/schedule.h"

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

namespace stowsim::model {
namespace {

/// A history whose epoch i + 1 has validation loss val[i].
std::vector<EpochStats> History(const std::vector<double>& val) {
  std::vector<EpochStats> h;
  for (size_t i = 0; i < val.size(); ++i) {
    EpochStats e;
    e.epoch = static_cast<int>(i) + 1;
    e.val_loss = val[i];
    h.push_back(e);
  }
  return h;
}

/// Feeds `curve` one epoch at a time, as the trainer does, until DecideStop
/// says stop; returns the epochs trained.
int EpochsTrained(const ScheduleOptions& options, int max_epochs, const std::vector<double>& curve,
                  StopDecision* last) {
  std::vector<double> seen;
  while (!(*last = DecideStop(options, max_epochs, History(seen))).stop) {
    if (seen.size() == curve.size()) ADD_FAILURE() << "the curve ran out before a stop";
    if (seen.size() == curve.size()) break;
    seen.push_back(curve[seen.size()]);
  }
  return static_cast<int>(seen.size());
}

TEST(ScheduleTest, EarlyStoppingStopsPatienceEpochsAfterTheLowestValidationLoss) {
  // Lowest at epoch 5 (0.69); epochs 6, 7 and 8 bring none lower, so with
  // patience 3 the run stops after epoch 8, even though epoch 10 would be lower.
  const std::vector<double> curve = {1.0, 0.8, 0.7, 0.72, 0.69, 0.71, 0.70, 0.695, 0.75, 0.5};
  ScheduleOptions o;
  o.patience = 3;
  StopDecision d;
  EXPECT_EQ(EpochsTrained(o, 100, curve, &d), 8);
  EXPECT_EQ(d.best_epoch, 5);
  EXPECT_EQ(d.reason,
            "early stop: no lower validation loss in the 3 epochs after epoch 5 (0.6900)");
  // Patience 5 lets epoch 10 in.
  o.patience = 5;
  EXPECT_EQ(EpochsTrained(o, 10, curve, &d), 10);
  EXPECT_EQ(d.best_epoch, 10);
  EXPECT_EQ(d.reason, "reached --max-epochs 10");
}

TEST(ScheduleTest, AnEqualLossIsNoImprovementAndTheFirstEpochToReachItIsTheBest) {
  ScheduleOptions o;
  o.patience = 2;
  StopDecision d;
  EXPECT_EQ(EpochsTrained(o, 100, {0.9, 0.5, 0.5, 0.5, 0.1}, &d), 4);
  EXPECT_EQ(d.best_epoch, 2);
  EXPECT_EQ(BestEpoch(History({0.9, 0.5, 0.5})), 2);
}

TEST(ScheduleTest, WithoutPatienceTheRunTrainsItsMaxEpochs) {
  StopDecision d;
  EXPECT_EQ(EpochsTrained(ScheduleOptions{}, 4, {1, 2, 3, 4, 5, 6}, &d), 4);
  EXPECT_EQ(d.best_epoch, 1);
}

TEST(ScheduleTest, NoValidationLossHasNoBestEpoch) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(BestEpoch(History({nan, nan})), 0);
  ScheduleOptions o;
  o.patience = 2;
  const StopDecision d = DecideStop(o, 10, History({nan, nan}));
  EXPECT_TRUE(d.stop);
  EXPECT_EQ(d.reason, "early stop: no validation loss in 2 epochs");
}

TEST(ScheduleTest, CosineFallsFromTheBaseRateToItsFloorOverTheMaxEpochs) {
  ScheduleOptions o;
  o.schedule = LrSchedule::kCosine;
  o.min_lr_fraction = 0.01;
  const double lr = 1e-3, floor = 1e-5;
  EXPECT_DOUBLE_EQ(EpochLearningRate(o, lr, 1, 10, {}), lr);
  EXPECT_NEAR(EpochLearningRate(o, lr, 6, 10, {}), (lr + floor) / 2, 1e-15);  // half-way
  double previous = lr;
  for (int e = 2; e <= 10; ++e) {
    const double now = EpochLearningRate(o, lr, e, 10, {});
    EXPECT_LT(now, previous) << "epoch " << e;
    EXPECT_GT(now, floor) << "epoch " << e;
    previous = now;
  }
  // The history does not enter.
  EXPECT_EQ(EpochLearningRate(o, lr, 4, 10, History({1, 2, 3})),
            EpochLearningRate(o, lr, 4, 10, {}));
}

TEST(ScheduleTest, PlateauCutsAfterLrPatienceEpochsWithoutALowerLossAndStopsAtItsFloor) {
  ScheduleOptions o;
  o.schedule = LrSchedule::kPlateau;
  o.lr_patience = 2;
  o.lr_factor = 0.5;
  o.min_lr_fraction = 0.2;
  // Epochs 3 and 4 are no lower than epoch 2: epoch 5 runs at half the rate;
  // epoch 5 improves, 6 and 7 do not: epoch 8 at a quarter, but the floor is 0.2.
  const std::vector<EpochStats> h = History({1.0, 0.5, 0.6, 0.55, 0.4, 0.45, 0.41});
  const double lr = 1.0;
  const std::vector<double> want = {1.0, 1.0, 1.0, 1.0, 0.5, 0.5, 0.5, 0.25};
  for (int e = 1; e <= 7; ++e)
    EXPECT_DOUBLE_EQ(EpochLearningRate(o, lr, e, 99, h), want[e - 1]) << e;
  o.min_lr_fraction = 0.3;
  EXPECT_DOUBLE_EQ(EpochLearningRate(o, lr, 8, 99, h), 0.3);
  o.min_lr_fraction = 0.2;
  EXPECT_DOUBLE_EQ(EpochLearningRate(o, lr, 8, 99, h), 0.25);
  // Only the epochs before the one asked for count.
  EXPECT_DOUBLE_EQ(EpochLearningRate(o, lr, 4, 99, h), 1.0);
}

TEST(ScheduleTest, ScheduleNamesRoundTrip) {
  for (LrSchedule s : {LrSchedule::kConstant, LrSchedule::kCosine, LrSchedule::kPlateau}) {
    EXPECT_EQ(ParseSchedule(ScheduleName(s)), s);
  }
  EXPECT_FALSE(ParseSchedule("step").has_value());
}

}  // namespace
}  // namespace stowsim::model
