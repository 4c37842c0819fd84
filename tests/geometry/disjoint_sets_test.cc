#include "dsavoid/geometry/disjoint_sets.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace dsavoid {
namespace {

TEST(DisjointSetsTest, EachElementStartsAlone) {
  DisjointSets sets(4);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(sets.Find(i), i);
  DisjointSets none(0);  // no element: nothing to find
}

TEST(DisjointSetsTest, JoinPutsBothUnderTheRootOfTheSecond) {
  DisjointSets sets(6);
  sets.Join(0, 1);
  EXPECT_EQ(sets.Find(0), 1);
  EXPECT_EQ(sets.Find(1), 1);
  sets.Join(1, 2);  // {0, 1} under 2
  sets.Join(3, 4);
  sets.Join(2, 4);  // {0, 1, 2} under {3, 4}'s root
  for (int i : {0, 1, 2, 3, 4}) EXPECT_EQ(sets.Find(i), 4) << i;
  EXPECT_EQ(sets.Find(5), 5);
  sets.Join(0, 3);  // one set already: unchanged
  EXPECT_EQ(sets.Find(0), 4);
}

TEST(DisjointSetsTest, JoinUnderSmallerRootWhateverTheOrder) {
  DisjointSets sets(6);
  sets.JoinUnderSmallerRoot(5, 3);
  EXPECT_EQ(sets.Find(5), 3);
  sets.JoinUnderSmallerRoot(1, 4);
  sets.JoinUnderSmallerRoot(4, 5);  // {1, 4} and {3, 5}: root 1
  for (int i : {1, 3, 4, 5}) EXPECT_EQ(sets.Find(i), 1) << i;
  EXPECT_EQ(sets.Find(0), 0);
  EXPECT_EQ(sets.Find(2), 2);
  sets.JoinUnderSmallerRoot(3, 4);  // one set already: unchanged
  EXPECT_EQ(sets.Find(3), 1);
}

// Random joins: the sets are those of a labelling relabelled at each join,
// and roots do not move with the Find calls (path halving keeps them).
TEST(DisjointSetsTest, RandomJoinsMatchRelabelling) {
  constexpr int kN = 200;
  std::mt19937 random(7);
  std::uniform_int_distribution<int> element(0, kN - 1);
  DisjointSets sets(kN);
  std::vector<int> label(kN);
  for (int i = 0; i < kN; ++i) label[i] = i;
  for (int join = 0; join < 150; ++join) {
    const int a = element(random);
    const int b = element(random);
    const int root_b = sets.Find(b);
    sets.Join(a, b);
    EXPECT_EQ(sets.Find(a), root_b);
    const int from = label[a];
    for (int& l : label) {
      if (l == from) l = label[b];
    }
  }
  for (int i = 0; i < kN; ++i) {
    for (int j = 0; j < kN; ++j) {
      ASSERT_EQ(sets.Find(i) == sets.Find(j), label[i] == label[j])
          << i << " " << j;
    }
  }
}

}  // namespace
}  // namespace dsavoid
