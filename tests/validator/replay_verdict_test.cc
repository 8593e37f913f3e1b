// The replay's verdict logic (validator/internal/replay_verdict.h) on
// constructed inputs: which failure is kept, the workspace pre-check, each
// judge's threshold and its words. Default thresholds (config/replay.yaml).
#include "validator/internal/replay_verdict.h"

#include <cmath>

#include <gtest/gtest.h>

namespace stowsim::validator {
namespace {

using internal::FailureLog;
using internal::Finding;

TEST(FailureLogTest, KeepsTheEarliestFailureAndTheFirstReportedAmongEqualTimes) {
  FailureLog log;
  EXPECT_TRUE(log.empty());
  log.Report({ReplayVerdict::kItemDamageForce, "late"}, 2.0, 1);
  log.Report({ReplayVerdict::kBlocked, "early"}, 1.0, 1);
  log.Report({ReplayVerdict::kItemEjected, "same time, later"}, 1.0, 2);
  log.Report({ReplayVerdict::kInsufficientReach, "later still"}, 3.0, 2);
  ASSERT_FALSE(log.empty());
  EXPECT_EQ(log.first().verdict, ReplayVerdict::kBlocked);
  EXPECT_EQ(log.first().detail, "early");
  EXPECT_EQ(log.first().time, 1.0);
  EXPECT_EQ(log.first().step, 1);
}

TEST(FailureLogTest, RecordFailureNamesTheStepAndItsPrimitive) {
  const std::vector<TrajectoryStep> t = {
      {Primitive::kApproach, StraightPlacement(-0.07, 0, 0.1, 0, 0)},
      {Primitive::kExtendBlade, StraightPlacement(-0.02, 0, 0.1, 0, 0.2)}};
  ReplayResult r;
  internal::RecordFailure({ReplayVerdict::kBlocked, 0.75, 1, "it stalled"}, t, &r);
  EXPECT_EQ(r.verdict, ReplayVerdict::kBlocked);
  EXPECT_EQ(r.failed_step, 1);
  EXPECT_EQ(r.failure_time, 0.75);
  EXPECT_EQ(r.detail, "step 1 (ExtendBlade): it stalled");
  EXPECT_EQ(FormatReplayResult(r), "blocked at step 1 (ExtendBlade): it stalled");
}

TEST(CheckWorkspaceTest, RefusesTheFirstStepBeyondTheStrokeOrOutsideTheWorkspace) {
  const PodGeometry pod;
  std::vector<TrajectoryStep> t = {
      {Primitive::kApproach, StraightPlacement(-0.07, 0, 0.1, 0, 0)},
      {Primitive::kExtendBlade, StraightPlacement(-0.02, 0, 0.1, 0, 0.2)}};
  EXPECT_FALSE(internal::CheckWorkspace(t, pod, 0.3).has_value());
  t[1].placement.extension = 0.4;
  auto failure = internal::CheckWorkspace(t, pod, 0.3);
  ASSERT_TRUE(failure.has_value());
  EXPECT_EQ(failure->verdict, ReplayVerdict::kInsufficientReach);
  EXPECT_EQ(failure->step, 1);
  EXPECT_EQ(failure->time, 0);
  EXPECT_EQ(failure->detail, "extension 40.0 cm exceeds the blade's stroke 30.0 cm");
  t[0].placement = StraightPlacement(-0.02, 0.6, 0.1, 0, 0);  // far beside the pod
  failure = internal::CheckWorkspace(t, pod, 0.3);
  ASSERT_TRUE(failure.has_value());
  EXPECT_EQ(failure->step, 0);
  EXPECT_EQ(failure->detail,
            "blade root (-0.020, 0.600, 0.100) m is outside the workspace in front of the pod");
}

TEST(JudgeTest, ItemDamageIsAForceAboveTheLimit) {
  const ReplayConfig c;  // 50 N
  EXPECT_FALSE(internal::JudgeItemForce(2, "box", 50.0, c).has_value());
  const auto finding = internal::JudgeItemForce(2, "box", 61.3, c);
  ASSERT_TRUE(finding.has_value());
  EXPECT_EQ(finding->verdict, ReplayVerdict::kItemDamageForce);
  EXPECT_EQ(finding->detail, "item 2 (box): blade contact force 61.3 N > 50.0 N");
}

TEST(JudgeTest, WallDeflectionUsesTheBackOrLateralLimitsAndNamesWhoDidIt) {
  const ReplayConfig c;  // back 12 / 30 mm, lateral 10 / 20 mm
  EXPECT_FALSE(internal::JudgeWallDeflection(WallFace::kBack, 0.011, 0.029, c).has_value());
  auto f = internal::JudgeWallDeflection(WallFace::kBack, 0.013, 0.0, c);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->verdict, ReplayVerdict::kBackWallPushThrough);
  EXPECT_EQ(f->detail, "back wall deflected 13.0 mm > 12.0 mm by the blade");
  // 11 mm is within the back wall's limit but beyond a side wall's.
  f = internal::JudgeWallDeflection(WallFace::kLeft, 0.011, 0.0, c);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->verdict, ReplayVerdict::kLateralWallCollision);
  EXPECT_EQ(f->detail, "left wall deflected 11.0 mm > 10.0 mm by the blade");
  f = internal::JudgeWallDeflection(WallFace::kTop, 0.002, 0.025, c);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->detail, "top wall deflected 25.0 mm > 20.0 mm by items the blade pushed");
  // Both over: the blade is named.
  f = internal::JudgeWallDeflection(WallFace::kRight, 0.015, 0.025, c);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->detail, "right wall deflected 15.0 mm > 10.0 mm by the blade");
}

Eigen::Isometry3d Pose(double x, double y, double z, double tilt = 0) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX()).toRotationMatrix();
  X.translation() = Eigen::Vector3d(x, y, z);
  return X;
}

TEST(JudgeTest, ItemMotionMeasuresDisplacementAndTiltAndFlagsTopplingAndEjection) {
  const PodGeometry pod;
  const ReplayConfig c;  // 45 deg, 1 cm margin
  ItemReplay item;
  EXPECT_FALSE(internal::JudgeItemMotion(0, "box", Pose(0.1, 0, 0.05), Pose(0.13, 0.04, 0.05, 0.5),
                                         pod, c, &item)
                   .has_value());
  EXPECT_NEAR(item.displacement, 0.05, 1e-12);
  EXPECT_NEAR(item.tilt, 0.5, 1e-12);
  EXPECT_FALSE(item.toppled);
  EXPECT_FALSE(item.ejected);
  internal::JudgeItemMotion(0, "box", Pose(0.1, 0, 0.05), Pose(0.1, 0, 0.05, 1.0), pod, c, &item);
  EXPECT_TRUE(item.toppled);
  // Pushed out through the opening, more than the margin in front of it.
  const auto finding = internal::JudgeItemMotion(3, "bottle", Pose(0.02, 0, 0.05),
                                                 Pose(-0.05, 0, 0.05), pod, c, &item);
  ASSERT_TRUE(finding.has_value());
  EXPECT_TRUE(item.ejected);
  EXPECT_EQ(finding->verdict, ReplayVerdict::kItemEjected);
  EXPECT_EQ(finding->detail, "item 3 (bottle) pushed out of the pod to (-0.050, 0.000, 0.050) m");
  // Within the margin, or already out in front at the start: not ejected.
  EXPECT_FALSE(internal::JudgeItemMotion(3, "bottle", Pose(0.02, 0, 0.05), Pose(-0.009, 0, 0.05),
                                         pod, c, &item)
                   .has_value());
  EXPECT_FALSE(internal::JudgeItemMotion(3, "bottle", Pose(-0.05, 0, 0.05), Pose(-0.06, 0, 0.05),
                                         pod, c, &item)
                   .has_value());
  EXPECT_FALSE(item.ejected);
}

TEST(JudgeTest, ReachIsTheExtensionWithinToleranceAndTheTipAtTheItems) {
  const ReplayConfig c;  // 1 cm
  EXPECT_TRUE(internal::ReachedExtension(0.19, 0.2, c));
  EXPECT_FALSE(internal::ReachedExtension(0.189, 0.2, c));
  auto f = internal::JudgeReach(0.15, 0.2, false, 2, 0.13, 0.1, c);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->verdict, ReplayVerdict::kInsufficientReach);
  EXPECT_EQ(f->detail, "extension 15.0 cm of the commanded 20.0 cm");
  f = internal::JudgeReach(0.2, 0.2, false, 2, 0.10, 0.15, c);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->detail, "blade tip at x = 10.0 cm, short of the mean item depth 15.0 cm");
  EXPECT_FALSE(internal::JudgeReach(0.2, 0.2, false, 0, 0.10, 0.15, c).has_value());  // no items
  EXPECT_FALSE(internal::JudgeReach(0.2, 0.2, false, 2, 0.145, 0.15, c).has_value());
  // A force-limited extension is reported, not judged.
  EXPECT_FALSE(internal::JudgeReach(0.05, 0.2, true, 2, 0.03, 0.15, c).has_value());
}

TEST(JudgeTest, BlockedFindingsNameThePrimitiveForceAndShortfall) {
  const Finding stalled = internal::StalledAtForceLimit(Primitive::kExtendBlade, 31.04, 0.052);
  EXPECT_EQ(stalled.verdict, ReplayVerdict::kBlocked);
  EXPECT_EQ(stalled.detail,
            "ExtendBlade stalled at the force limit (31.0 N on the blade), 5.2 cm short of its "
            "target");
  const Finding stopped = internal::StoppedShort(Primitive::kApproach, 0.021, 12.0);
  EXPECT_EQ(stopped.verdict, ReplayVerdict::kBlocked);
  EXPECT_EQ(stopped.detail, "Approach stopped 2.1 cm short of its target with 12.0 N on the blade");
}

}  // namespace
}  // namespace stowsim::validator
