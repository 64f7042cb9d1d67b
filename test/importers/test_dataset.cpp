// importers/dataset.hpp: Dataset::count keeps the counts in the order given (duplicates too), and
// describe() prints one indented line per count ("  N  what") then one per note ("  note: ...").
#include <gtest/gtest.h>

#include <string>

#include "importers/dataset.hpp"

using glint::importers::Dataset;
using glint::importers::describe;

TEST(Dataset, CountKeepsOrderAndDuplicates) {
  Dataset d;
  d.count("uwb_ranges.csv rows", 4020);
  d.count("anchor ranges (not used)", 3140);
  d.count("uwb_ranges.csv rows", 1);
  ASSERT_EQ(d.counts.size(), 3u);
  EXPECT_EQ(d.counts[0].first, "uwb_ranges.csv rows");
  EXPECT_EQ(d.counts[0].second, 4020);
  EXPECT_EQ(d.counts[1].second, 3140);
  EXPECT_EQ(d.counts[2].second, 1);
}

TEST(Dataset, DescribeEmptyIsEmpty) { EXPECT_EQ(describe(Dataset{}), ""); }

TEST(Dataset, DescribeCountsThenNotes) {
  Dataset d;
  d.notes.push_back("heading = integral of wz from 0");
  d.count("rows", 12);
  d.count("dropped (non-finite)", 0);
  d.count("big", int64_t{5'000'000'000});
  d.notes.push_back("second note");
  EXPECT_EQ(describe(d),
            "  12  rows\n"
            "  0  dropped (non-finite)\n"
            "  5000000000  big\n"
            "  note: heading = integral of wz from 0\n"
            "  note: second note\n");
}

TEST(Dataset, Defaults) {
  const Dataset d;
  EXPECT_FALSE(d.mocap_derived_odometry);
  EXPECT_FALSE(d.heights_measured);
  const glint::importers::RangeSample r;
  EXPECT_EQ(r.tag_a, -1);  // the body origin
  EXPECT_EQ(r.tag_b, -1);
}
