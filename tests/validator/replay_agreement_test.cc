// The static-validity vs replay-success counting (validator/agreement.h).
#include "validator/agreement.h"

#include <gtest/gtest.h>

namespace stowsim::validator {
namespace {

TEST(AgreementTest, CountsTheConfusionMatrixAndListsDisagreements) {
  const std::vector<AgreementRow> rows = {
      {0, Strategy::kDirect, 0.2, ReplayVerdict::kSuccess, ""},
      {1, Strategy::kDirect, 0.9, ReplayVerdict::kBlocked, "step 1 (ExtendBlade): stalled"},
      {2, Strategy::kCorner, 1.5, ReplayVerdict::kSuccess, ""},
      {3, Strategy::kWall, 3.0, ReplayVerdict::kBackWallPushThrough, "back"},
      {4, Strategy::kWall, 0.0, ReplayVerdict::kSuccess, ""},
  };
  const AgreementReport r = ComputeAgreement(rows);
  EXPECT_EQ(r.episodes, 5);
  EXPECT_EQ(r.counts[1][1], 2);  // valid, success
  EXPECT_EQ(r.counts[1][0], 1);  // valid, failure
  EXPECT_EQ(r.counts[0][1], 1);  // invalid, success
  EXPECT_EQ(r.counts[0][0], 1);  // invalid, failure
  ASSERT_EQ(r.disagreements.size(), 2u);
  EXPECT_EQ(r.disagreements[0].episode, 1u);
  EXPECT_EQ(r.disagreements[1].episode, 2u);
  EXPECT_DOUBLE_EQ(r.success_rate, 0.6);
  EXPECT_DOUBLE_EQ(r.agreement, 0.6);
  EXPECT_EQ(r.verdicts[static_cast<int>(ReplayVerdict::kBlocked)], 1);
  // Per strategy the same counts, split.
  const Confusion& wall = r.by_strategy[static_cast<int>(Strategy::kWall)];
  int per_strategy = 0;
  for (const Confusion& c : r.by_strategy) per_strategy += c.episodes;
  EXPECT_EQ(per_strategy, r.episodes);
  EXPECT_EQ(wall.episodes, 2);
  EXPECT_DOUBLE_EQ(wall.agreement, 1.0);  // rows 3 and 4: invalid + failure, valid + success
  const Confusion& direct = r.by_strategy[static_cast<int>(Strategy::kDirect)];
  EXPECT_EQ(direct.counts[1][0], 1);
  EXPECT_DOUBLE_EQ(direct.success_rate, 0.5);
  const std::string csv = AgreementCsv(r);
  EXPECT_EQ(csv.rfind("strategy,static,replay,count\nall,valid,success,2\nall,valid,failure,1\n"
                      "all,invalid,success,1\nall,invalid,failure,1\nDirect,",
                      0),
            0u)
      << csv;
  const std::string text = FormatAgreement(r);
  EXPECT_NE(text.find("replay success 3/5 (60.0 %)"), std::string::npos) << text;
  EXPECT_NE(text.find("blocked 1;"), std::string::npos) << text;
  const std::string json = AgreementJson(r);
  EXPECT_NE(json.find("\"valid_failure\": 1"), std::string::npos) << json;
  EXPECT_NE(json.find("\"by_strategy\""), std::string::npos) << json;
  EXPECT_NE(text.find("per strategy"), std::string::npos) << text;
}

TEST(AgreementTest, EmptyInputGivesZeroes) {
  const AgreementReport r = ComputeAgreement({});
  EXPECT_EQ(r.episodes, 0);
  EXPECT_EQ(r.success_rate, 0);
  EXPECT_TRUE(r.disagreements.empty());
}

}  // namespace
}  // namespace stowsim::validator
