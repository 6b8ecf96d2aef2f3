#include "strnav/planning/reeds_shepp.h"

#include <cmath>
#include <random>
#include <set>

#include <gtest/gtest.h>

namespace strnav::planning {
namespace {

using vehicle::Pose2;

double AngleDiff(double a, double b) { return std::remainder(a - b, 2.0 * M_PI); }

void ExpectEndsAt(const Pose2& start, const CurvePath& p, const Pose2& goal, double tol) {
  const Pose2 end = PoseAlong(start, p, p.length_m() + 1.0);
  EXPECT_NEAR(end.x_m, goal.x_m, tol) << p.Word();
  EXPECT_NEAR(end.y_m, goal.y_m, tol) << p.Word();
  EXPECT_NEAR(AngleDiff(end.yaw_rad, goal.yaw_rad), 0.0, tol) << p.Word();
}

Pose2 RandomPose(std::mt19937* rng, double extent) {
  std::uniform_real_distribution<double> xy(-extent, extent), yaw(-M_PI, M_PI);
  return {xy(*rng), xy(*rng), yaw(*rng)};
}

TEST(ReedsShepp, StraightAheadAndBehindAreTheDistance) {
  const CurvePath ahead =
      ShortestReedsShepp({1, 2, 0.3}, {1 + 5 * std::cos(0.3), 2 + 5 * std::sin(0.3), 0.3}, 1.5);
  EXPECT_NEAR(ahead.length_m(), 5.0, 1e-9);
  EXPECT_EQ(ahead.Word(), "S+");
  EXPECT_EQ(ahead.gear_changes(), 0);
  const CurvePath behind = ShortestReedsShepp({0, 0, 0}, {-3, 0, 0}, 1.5);
  EXPECT_NEAR(behind.length_m(), 3.0, 1e-9);
  EXPECT_EQ(behind.Word(), "S-");
  EXPECT_TRUE(ShortestReedsShepp({1, 1, 1}, {1, 1, 1}, 2.0).pieces.empty());
}

TEST(ReedsShepp, AQuarterTurnIsOneArc) {
  const double r = 2.5;
  const CurvePath left = ShortestReedsShepp({0, 0, 0}, {r, r, M_PI / 2}, r);
  EXPECT_NEAR(left.length_m(), r * M_PI / 2, 1e-9);
  EXPECT_EQ(left.Word(), "L+");
  const CurvePath right = ShortestReedsShepp({0, 0, 0}, {r, -r, -M_PI / 2}, r);
  EXPECT_NEAR(right.length_m(), r * M_PI / 2, 1e-9);
  EXPECT_EQ(right.Word(), "R+");
  const CurvePath back = ShortestReedsShepp({0, 0, 0}, {-r, r, -M_PI / 2}, r);  // reverse, left
  EXPECT_NEAR(back.length_m(), r * M_PI / 2, 1e-9);
  EXPECT_EQ(back.Word(), "L-");
}

// Reversing the path (goal to start), reflecting both poses about the start's axis and
// flipping time keep the length.
TEST(ReedsShepp, SymmetricQueriesHaveEqualLengths) {
  std::mt19937 rng(7);
  for (int k = 0; k < 500; ++k) {
    const Pose2 g = RandomPose(&rng, 6.0);
    const double len = ShortestReedsShepp({0, 0, 0}, g, 1.0).length_m();
    EXPECT_NEAR(ShortestReedsShepp(g, {0, 0, 0}, 1.0).length_m(), len, 1e-9);
    EXPECT_NEAR(ShortestReedsShepp({0, 0, 0}, {g.x_m, -g.y_m, -g.yaw_rad}, 1.0).length_m(), len,
                1e-9);
    EXPECT_NEAR(ShortestReedsShepp({0, 0, 0}, {-g.x_m, g.y_m, -g.yaw_rad}, 1.0).length_m(), len,
                1e-9);
    // Scaled: twice the radius and twice the distances, twice the length.
    EXPECT_NEAR(ShortestReedsShepp({0, 0, 0}, {2 * g.x_m, 2 * g.y_m, g.yaw_rad}, 2.0).length_m(),
                2 * len, 1e-9);
  }
}

// Every candidate of every family reaches the goal; the shortest is no longer than any
// of them, nor than the shortest forward-only (Dubins) path, and at least the distance
// and the turn.
TEST(ReedsShepp, RandomPairsEndAtTheGoalAndTheShortestIsTheLeast) {
  std::mt19937 rng(42);
  std::set<std::string> words;
  for (int k = 0; k < 3000; ++k) {
    const double r = std::uniform_real_distribution<double>(0.3, 3.0)(rng);
    const Pose2 s = RandomPose(&rng, 8.0), g = RandomPose(&rng, 8.0);
    const std::vector<CurvePath> all = ReedsSheppCandidates(s, g, r);
    ASSERT_FALSE(all.empty());
    const CurvePath best = ShortestReedsShepp(s, g, r);
    EXPECT_NEAR(ReedsSheppLength(s, g, r), best.length_m(), 1e-9);
    for (const CurvePath& c : all) {
      ExpectEndsAt(s, c, g, 1e-9);
      EXPECT_LE(best.length_m(), c.length_m() + 1e-12);
      EXPECT_LE(c.pieces.size(), 5u);
      words.insert(c.Word());
    }
    // The sampled path: steps of at most step_m, gears as the pieces, ends at the goal.
    const std::vector<PathSample> samples = SamplePath(s, best, 0.1);
    ASSERT_GE(samples.size(), 2u);
    EXPECT_NEAR(samples.front().pose.x_m, s.x_m, 1e-12);
    EXPECT_NEAR(samples.back().pose.x_m, g.x_m, 1e-9);
    EXPECT_NEAR(samples.back().pose.y_m, g.y_m, 1e-9);
    EXPECT_NEAR(AngleDiff(samples.back().pose.yaw_rad, g.yaw_rad), 0.0, 1e-9);
    EXPECT_NEAR(samples.back().s_m, best.length_m(), 1e-9);
    for (size_t i = 1; i < samples.size(); ++i) {
      const Pose2 &a = samples[i - 1].pose, &b = samples[i].pose;
      EXPECT_LE(std::hypot(b.x_m - a.x_m, b.y_m - a.y_m), 0.1 + 1e-9);
      const double along =
          (b.x_m - a.x_m) * std::cos(a.yaw_rad) + (b.y_m - a.y_m) * std::sin(a.yaw_rad);
      EXPECT_EQ(along < 0.0, samples[i].reverse);
      // curvature at most 1 / r
      EXPECT_LE(std::abs(b.yaw_rad - a.yaw_rad), (samples[i].s_m - samples[i - 1].s_m) / r + 1e-9);
    }
    EXPECT_GE(best.length_m(), std::hypot(g.x_m - s.x_m, g.y_m - s.y_m) - 1e-9);
    EXPECT_GE(best.length_m(), r * std::abs(AngleDiff(g.yaw_rad, s.yaw_rad)) - 1e-9);
    const std::vector<CurvePath> dubins = DubinsCandidates(s, g, r);
    ASSERT_FALSE(dubins.empty());
    for (const CurvePath& d : dubins) {
      ExpectEndsAt(s, d, g, 1e-9);
      EXPECT_EQ(d.Word().find('-'), std::string::npos) << d.Word();
      EXPECT_LE(best.length_m(), d.length_m() + 1e-9);
    }
    EXPECT_LE(best.length_m(), ShortestDubins(s, g, r).length_m() + 1e-9);
  }
  // Every formula under every symmetry contributes: the paper's 48 words (signed).
  EXPECT_EQ(words.size(), 48u);
}

TEST(ReedsShepp, ForwardOnlyPathsOfKnownLength) {
  // Dubins: straight ahead is the distance; straight behind needs a turn round.
  EXPECT_NEAR(ShortestDubins({0, 0, 0}, {4, 0, 0}, 1.0).length_m(), 4.0, 1e-9);
  EXPECT_GT(ShortestDubins({0, 0, 0}, {-4, 0, 0}, 1.0).length_m(), 4.0 + M_PI);
  // A half turn onto the parallel lane 2 r to the left: one half circle.
  EXPECT_NEAR(ShortestDubins({0, 0, 0}, {0, 2, M_PI}, 1.0).length_m(), M_PI, 1e-9);
}

// VisitSamples hands over SamplePath's samples in order and stops where told.
TEST(ReedsShepp, VisitSamplesStopsAtTheFirstRefusal) {
  const Pose2 s{0, 0, 0}, g{-2, 3, 2.0};
  const CurvePath p = ShortestReedsShepp(s, g, 1.0);
  const std::vector<PathSample> all = SamplePath(s, p, 0.1);
  std::vector<PathSample> seen;
  EXPECT_TRUE(VisitSamples(s, p, 0.1, [&](const PathSample& q) {
    seen.push_back(q);
    return true;
  }));
  ASSERT_EQ(seen.size(), all.size());
  for (size_t i = 0; i < all.size(); ++i) EXPECT_EQ(seen[i].pose.x_m, all[i].pose.x_m);
  int calls = 0;
  EXPECT_FALSE(VisitSamples(s, p, 0.1, [&](const PathSample&) { return ++calls < 5; }));
  EXPECT_EQ(calls, 5);
}

TEST(ReedsShepp, InvalidInputsAreNamed) {
  EXPECT_THROW(ShortestReedsShepp({0, 0, 0}, {1, 0, 0}, 0.0), std::invalid_argument);
  EXPECT_THROW(ShortestReedsShepp({0, 0, 0}, {1, 0, 0}, NAN), std::invalid_argument);
  try {
    ShortestReedsShepp({0, 0, 0}, {INFINITY, 0, 0}, 1.0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("goal"), std::string::npos);
  }
  EXPECT_THROW(SamplePath({0, 0, 0}, ShortestReedsShepp({0, 0, 0}, {1, 0, 0}, 1.0), 0.0),
               std::invalid_argument);
}

}  // namespace
}  // namespace strnav::planning
