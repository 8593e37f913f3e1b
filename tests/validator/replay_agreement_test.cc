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
  EXPECT_EQ(AgreementCsv(r),
            "static,replay,count\nvalid,success,2\nvalid,failure,1\ninvalid,success,1\n"
            "invalid,failure,1\n");
  const std::string text = FormatAgreement(r);
  EXPECT_NE(text.find("replay success 3/5 (60.0 %)"), std::string::npos) << text;
  EXPECT_NE(text.find("blocked 1;"), std::string::npos) << text;
  const std::string json = AgreementJson(r);
  EXPECT_NE(json.find("\"valid_failure\": 1"), std::string::npos) << json;
}

TEST(AgreementTest, EmptyInputGivesZeroes) {
  const AgreementReport r = ComputeAgreement({});
  EXPECT_EQ(r.episodes, 0);
  EXPECT_EQ(r.success_rate, 0);
  EXPECT_TRUE(r.disagreements.empty());
}

}  // namespace
}  // namespace stowsim::validator
