// The user documentation against the code: docs/config.md holds the table of keys that
// `granseg check --keys` prints from the key table, so a key added, removed or changed
// without its row fails here.
#include <gtest/gtest.h>

#include <string>

#include "scenario/config_parse.hpp"
#include "support/test_support.hpp"

using namespace granseg;
using namespace granseg::testing;

TEST(Docs, ConfigPageHoldsTheKeyTable) {
  const Proc p = run_granseg({"check", "--keys"});
  ASSERT_EQ(p.code, 0) << p.err;
  const std::string page = slurp(fs::path(GRANSEG_SOURCE_DIR) / "docs" / "config.md");
  ASSERT_FALSE(page.empty());
  for (const auto& k : config_key_table())
    EXPECT_NE(page.find("| `" + k.key + "` |"), std::string::npos) << "docs/config.md has no row for " << k.key;
  EXPECT_NE(page.find(p.out), std::string::npos)
      << "docs/config.md's table differs from `granseg check --keys`: paste that command's output into it";
}

TEST(Docs, KeyTableGivesEveryKeyAMeaningAndAllowedValues) {
  const auto rows = config_key_table();
  EXPECT_GE(rows.size(), 50u);
  for (const auto& k : rows) {
    EXPECT_FALSE(k.meaning.empty()) << k.key;
    EXPECT_FALSE(k.allowed.empty()) << k.key;
    EXPECT_TRUE(is_config_key(k.key)) << k.key;
  }
}
