// estimator/sources/source_status.cpp: one distinct name per reason, "?" for a value outside the
// enum, the source bits distinct single bits, and the default status (no data, not valid).
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "estimator/sources/source_status.hpp"

using namespace glint::estimator;

TEST(SourceStatusNames, DistinctAndNonEmpty) {
  std::set<std::string> names;
  for (int r = static_cast<int>(SourceReason::kOk); r <= static_cast<int>(SourceReason::kFusionGated); ++r) {
    const std::string n = sourceReasonName(static_cast<SourceReason>(r));
    EXPECT_NE(n, "?") << r;
    EXPECT_FALSE(n.empty());
    EXPECT_EQ(n.find(' '), std::string::npos) << n;  // one token: logs and status details split on spaces
    names.insert(n);
  }
  EXPECT_EQ(names.size(), 7u);
  EXPECT_STREQ(sourceReasonName(SourceReason::kBearingOnly), "bearing-only");
}

TEST(SourceStatusNames, OutsideTheEnumIsQuestionMark) {
  EXPECT_STREQ(sourceReasonName(static_cast<SourceReason>(7)), "?");
  EXPECT_STREQ(sourceReasonName(static_cast<SourceReason>(-1)), "?");
  EXPECT_STREQ(sourceReasonName(static_cast<SourceReason>(1000)), "?");
}

TEST(SourceStatusNames, BitsAreDistinctSingleBits) {
  const unsigned bits[] = {kSourceBitUwb, kSourceBitReflection, kSourceBitRange, kSourceBitMarkerBaseline};
  unsigned all = 0;
  for (unsigned b : bits) {
    EXPECT_EQ(b & (b - 1), 0u) << b;  // a power of two
    EXPECT_EQ(all & b, 0u) << b;
    all |= b;
  }
  EXPECT_EQ(all, 15u);  // they fit relative_pose_t.sources (int16)
}

TEST(SourceStatusNames, DefaultIsNoData) {
  const SourceStatus s;
  EXPECT_FALSE(s.valid);
  EXPECT_FALSE(s.gated);
  EXPECT_EQ(s.age_s, 0.0);
  EXPECT_EQ(s.reason, SourceReason::kNoData);
}
