// The planning budget study: one row per cap and method, a tighter iteration cap never passes
// more plans from the same initializations, and the caps and lists are checked.
#include "talon/experiments/budget.h"

#include <gtest/gtest.h>

#include "talon/core/error.h"
#include "talon/core/parse.h"
#include "talon/learn/prior.h"

namespace talon::experiments {
namespace {

TEST(Budget, ATighterCapPassesNoMorePlans) {
  const deploy::Session session;
  const int n = 6;
  const nlohmann::ordered_json j = runBudget(session, {3, 400}, {"heuristic", "online"},
                                             learn::defaultOfflinePriorPath(), 900, n, 2);
  const auto& rows = j.at("rows");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].at("cap").get<int>(), 3);
  EXPECT_EQ(rows[1].at("method").get<std::string>(), "online");
  for (int m = 0; m < 2; ++m) {
    const int tight = rows[m].at("passed").get<int>(), loose = rows[2 + m].at("passed").get<int>();
    EXPECT_LE(tight, loose) << m;
    EXPECT_LE(rows[m].at("median_iterations").get<double>(), 3.0);
  }
  // With three iterations the heuristic's guesses do not converge; with 400 they do.
  EXPECT_LT(rows[0].at("passed").get<int>(), n);
  EXPECT_GE(rows[2].at("passed").get<int>(), n - 1);
  EXPECT_NE(budgetMarkdown(j).find("| 400 |"), std::string::npos);

  EXPECT_THROW(runBudget(session, {0}, {"heuristic"}, "", 900, 2, 1), InputError);
  EXPECT_THROW(runBudget(session, {}, {"heuristic"}, "", 900, 2, 1), InputError);
  EXPECT_THROW(runBudget(session, {10}, {"best"}, "", 900, 2, 1), InputError);
}

TEST(Budget, IntegerListsAreStrict) {
  EXPECT_EQ(parseIntegerList("5,10,400", "--caps", 1, 1000), (std::vector<int>{5, 10, 400}));
  EXPECT_THROW(parseIntegerList("5,,10", "--caps", 1, 1000), InputError);
  EXPECT_THROW(parseIntegerList("5,5", "--caps", 1, 1000), InputError);
  EXPECT_THROW(parseIntegerList("0", "--caps", 1, 1000), InputError);
  EXPECT_THROW(parseIntegerList("", "--caps", 1, 1000), InputError);
  EXPECT_THROW(parseIntegerList("1e3", "--caps", 1, 1000), InputError);
}

}  // namespace
}  // namespace talon::experiments
