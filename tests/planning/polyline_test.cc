#include "strnav/planning/polyline.h"

#include <gtest/gtest.h>

namespace strnav::planning {
namespace {

using Eigen::Vector2d;

// An L: 3 m along x, then 4 m along y.
const std::vector<Vector2d> kL = {{0, 0}, {3, 0}, {3, 4}};

TEST(Polyline, ArcLengthsAndLength) {
  const std::vector<double> s = ArcLengths(kL);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_DOUBLE_EQ(s[0], 0.0);
  EXPECT_DOUBLE_EQ(s[1], 3.0);
  EXPECT_DOUBLE_EQ(s[2], 7.0);
  EXPECT_DOUBLE_EQ(PolylineLength(kL), 7.0);
  EXPECT_DOUBLE_EQ(PolylineLength({}), 0.0);
  EXPECT_DOUBLE_EQ(PolylineLength({{1, 1}}), 0.0);
}

TEST(Polyline, ProjectionGivesTheFootPointsArcLength) {
  EXPECT_NEAR(ProjectArcLength(kL, {1.5, -1.0}), 1.5, 1e-12);  // below the first leg
  EXPECT_NEAR(ProjectArcLength(kL, {5.0, 2.0}), 5.0, 1e-12);   // right of the second
  EXPECT_NEAR(ProjectArcLength(kL, {-2.0, 0.0}), 0.0, 1e-12);  // before the start
  EXPECT_NEAR(ProjectArcLength(kL, {3.0, 9.0}), 7.0, 1e-12);   // past the end
}

// A hairpin: 10 m out along y = 0, 1 m across, 10 m back along y = 1. A point at
// (2, 0.6) is nearer the way back (s = 19) than the way out (s = 2).
TEST(Polyline, WindowedProjectionStaysOnItsStretch) {
  const std::vector<Vector2d> hairpin = {{0, 0}, {10, 0}, {10, 1}, {0, 1}};
  const Vector2d p(2.0, 0.6);
  EXPECT_NEAR(ProjectArcLength(hairpin, p), 19.0, 1e-12);
  EXPECT_NEAR(ProjectArcLength(hairpin, p, 1.8, 2.0, 3.0), 2.0, 1e-12);  // followed out
  EXPECT_NEAR(ProjectArcLength(hairpin, p, 18.5, 2.0, 3.0), 19.0, 1e-12);
  // The window is of segments: the whole first leg is searched from s_hint = 12.
  EXPECT_NEAR(ProjectArcLength(hairpin, {4.0, -1.0}, 12.0, 2.5, 3.0), 4.0, 1e-12);
  EXPECT_NEAR(ProjectArcLength(hairpin, {4.0, -1.0}, 12.0, 1.5, 3.0), 17.0, 1e-12);  // not it
  // A hint past the end is clamped; a window over everything is the global search.
  EXPECT_NEAR(ProjectArcLength(hairpin, {-1.0, 1.0}, 50.0, 1.0, 1.0), 21.0, 1e-12);
  EXPECT_NEAR(ProjectArcLength(kL, {5.0, 2.0}, 0.0, 10.0, 10.0), 5.0, 1e-12);
  EXPECT_DOUBLE_EQ(ProjectArcLength({{1, 1}}, p, 0.0, 1.0, 1.0), 0.0);
}

TEST(Polyline, FromStartsAtThePointItself) {
  const std::vector<Vector2d> rest = PolylineFrom(kL, 4.0);
  ASSERT_EQ(rest.size(), 2u);
  EXPECT_NEAR((rest[0] - Vector2d(3, 1)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((rest[1] - Vector2d(3, 4)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(PolylineLength(rest), 3.0, 1e-12);
  // From 0: the whole path; from a vertex: no repeated point.
  EXPECT_EQ(PolylineFrom(kL, 0.0).size(), 3u);
  EXPECT_EQ(PolylineFrom(kL, 3.0).size(), 2u);
  // At or past the end: the last point with a direction.
  const std::vector<Vector2d> end = PolylineFrom(kL, 9.0);
  ASSERT_EQ(end.size(), 2u);
  EXPECT_EQ(end[1], Vector2d(3, 4));
  EXPECT_NEAR((end[1] - end[0]).norm(), 1e-3, 1e-12);
}

TEST(Polyline, PointAtArcLengthInterpolatesAndClamps) {
  EXPECT_NEAR((PointAtArcLength(kL, 4.0) - Vector2d(3, 1)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((PointAtArcLength(kL, 5.5) - Vector2d(3, 2.5)).norm(), 0.0, 1e-12);
  EXPECT_EQ(PointAtArcLength(kL, -1.0), kL.front());
  EXPECT_EQ(PointAtArcLength(kL, 9.0), kL.back());
  for (double s : {0.0, 1.5, 3.0, 4.0, 6.5}) {  // the point PolylineFrom starts at
    EXPECT_NEAR((PointAtArcLength(kL, s) - PolylineFrom(kL, s).front()).norm(), 0.0, 1e-12) << s;
  }
  EXPECT_EQ(PointAtArcLength({{2, 3}}, 1.0), Vector2d(2, 3));
}

TEST(Polyline, UpToEndsAtThePointItself) {
  const std::vector<Vector2d> head = PolylineUpTo(kL, 4.0);
  ASSERT_EQ(head.size(), 3u);
  EXPECT_NEAR((head[2] - Vector2d(3, 1)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(PolylineLength(head), 4.0, 1e-12);
  EXPECT_NEAR(PolylineLength(head) + PolylineLength(PolylineFrom(kL, 4.0)), PolylineLength(kL),
              1e-12);
  EXPECT_EQ(PolylineUpTo(kL, 3.0).size(), 2u);  // at a vertex: no repeated point
  EXPECT_EQ(PolylineUpTo(kL, 9.0), kL);         // past the end: the whole path
  EXPECT_EQ(PolylineUpTo(kL, 0.0).size(), 1u);
  EXPECT_TRUE(PolylineUpTo({}, 1.0).empty());
}

}  // namespace
}  // namespace strnav::planning
