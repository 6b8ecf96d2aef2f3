// The LIO's voxel-hash local map: its k nearest neighbours within a radius are the KD-tree's
// on constructed clouds, insertion keeps one point per voxel, cropping drops by distance.
#include "strnav/estimation/voxel_map.h"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <vector>

#include "strnav/estimation/icp3d.h"

namespace strnav::estimation {
namespace {

// Points on three planes (ground, two walls) and a cloud of scattered ones, all kept (the
// point voxel is far below their spacing).
std::vector<Eigen::Vector3d> ConstructedCloud(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-6.0, 6.0), n(-0.02, 0.02);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 3000; ++i) pts.emplace_back(u(*rng), u(*rng), n(*rng));         // ground
  for (int i = 0; i < 1500; ++i) pts.emplace_back(u(*rng), 2.0 + n(*rng), u(*rng));   // wall
  for (int i = 0; i < 1500; ++i) pts.emplace_back(-3.0 + n(*rng), u(*rng), u(*rng));  // wall
  for (int i = 0; i < 1000; ++i) pts.emplace_back(u(*rng), u(*rng), u(*rng));         // clutter
  return pts;
}

TEST(VoxelHashMap, KNearestWithinRadiusEqualsTheKdTrees) {
  std::mt19937 rng(7);
  const std::vector<Eigen::Vector3d> pts = ConstructedCloud(&rng);
  const KdTree3 tree(pts);
  std::uniform_real_distribution<double> u(-7.0, 7.0);
  // Cells larger, equal and smaller than the radius (3, 2 and 4+ cells per axis).
  for (const double cell : {1.5, 1.0, 0.4}) {
    VoxelHashMap3 map(1e-4, cell);
    for (const Eigen::Vector3d& p : pts) ASSERT_TRUE(map.Insert(p));
    ASSERT_EQ(map.size(), pts.size());
    int full = 0, partial = 0;
    for (int trial = 0; trial < 2000; ++trial) {
      const Eigen::Vector3d q(u(rng), u(rng), 0.5 * u(rng));
      const int k = 1 + trial % 8;
      const double r = 1.0;
      std::vector<int> idx;
      std::vector<double> d2_tree;
      tree.KNearest(q, k, &idx, &d2_tree);
      // The tree's k nearest, restricted to the radius, are the map's answer.
      size_t within = 0;
      while (within < d2_tree.size() && d2_tree[within] <= r * r) ++within;
      std::vector<Eigen::Vector3d> got;
      std::vector<double> d2;
      map.KNearest(q, k, r, &got, &d2);
      ASSERT_EQ(got.size(), within) << "cell " << cell << " query " << q.transpose();
      for (size_t i = 0; i < within; ++i) {
        EXPECT_EQ(got[i], pts[static_cast<size_t>(idx[i])]);
        EXPECT_DOUBLE_EQ(d2[i], d2_tree[i]);
      }
      (static_cast<int>(within) == k ? full : partial) += 1;
    }
    // Both cases were exercised.
    EXPECT_GT(full, 500);
    EXPECT_GT(partial, 100);
  }
}

TEST(VoxelHashMap, KeepsOnePointPerVoxelAndCropsByDistance) {
  VoxelHashMap3 map(0.5, 1.0);
  EXPECT_TRUE(map.Insert({0.1, 0.1, 0.1}));
  EXPECT_FALSE(map.Insert({0.4, 0.2, 0.3}));  // same 0.5 m voxel: the first is kept
  EXPECT_TRUE(map.Insert({0.6, 0.1, 0.1}));
  EXPECT_TRUE(map.Insert({-0.1, 0.1, 0.1}));  // the voxel below zero is another one
  EXPECT_TRUE(map.Insert({10.0, 0.0, 0.0}));
  EXPECT_EQ(map.size(), 4u);
  std::vector<Eigen::Vector3d> nn;
  std::vector<double> d2;
  map.KNearest({0.05, 0.0, 0.0}, 2, 1.0, &nn, &d2);
  ASSERT_EQ(nn.size(), 2u);
  EXPECT_EQ(nn[0], Eigen::Vector3d(0.1, 0.1, 0.1));
  EXPECT_EQ(nn[1], Eigen::Vector3d(-0.1, 0.1, 0.1));
  EXPECT_NEAR(d2[1], 0.0425, 1e-12);
  map.KNearest({0.05, 0.0, 0.0}, 5, 0.3, &nn, &d2);  // (0.6, 0.1, 0.1) is beyond 0.3 m
  EXPECT_EQ(nn.size(), 2u);
  map.Crop({0.0, 0.0, 0.0}, 5.0);
  EXPECT_EQ(map.size(), 3u);
  map.KNearest({10.0, 0.0, 0.0}, 1, 1.0, &nn, &d2);
  EXPECT_TRUE(nn.empty());
  // A cropped voxel can be filled again; the others still refuse.
  EXPECT_TRUE(map.Insert({10.1, 0.0, 0.0}));
  EXPECT_FALSE(map.Insert({0.2, 0.2, 0.2}));
  EXPECT_EQ(map.Points().size(), 4u);
  EXPECT_THROW(VoxelHashMap3(0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(VoxelHashMap3(0.1, std::nan("")), std::invalid_argument);
}

}  // namespace
}  // namespace strnav::estimation
