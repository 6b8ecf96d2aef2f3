// The encodings strnav_node and strnav_sim_node share (apps/ros/ros_wire.h) and the
// parameter reading (ros_params.h): round trips with known values, and the refusals.
#include <cmath>

#include <gtest/gtest.h>

#include "ros_params.h"
#include "ros_wire.h"

namespace strnav::ros_node {
namespace {

TEST(RosWire, GridRoundTripKeepsEveryCellAndTheOrigin) {
  planning::OccupancyGrid g(7, 5, 0.05, -1.5, 2.25, planning::Cell::kFree, 0.3);
  g.set({0, 0}, planning::Cell::kOccupied);
  g.set({6, 4}, planning::Cell::kUnknown);
  g.set({3, 2}, planning::Cell::kOccupied);
  const nav_msgs::OccupancyGrid m = ToRos(g, "map", ros::Time(1e9));
  EXPECT_EQ(m.data[0], 100);
  EXPECT_EQ(m.data[4 * 7 + 6], -1);
  EXPECT_EQ(m.data[2 * 7 + 3], 100);
  EXPECT_EQ(m.data[1], 0);
  const planning::OccupancyGrid b = FromRos(m);
  ASSERT_EQ(b.width(), 7);
  ASSERT_EQ(b.height(), 5);
  EXPECT_EQ(b.resolution_m(), 0.05);  // the decimal, not the float32 0.0500000007
  EXPECT_DOUBLE_EQ(b.origin_x_m(), -1.5);
  EXPECT_DOUBLE_EQ(b.origin_y_m(), 2.25);
  EXPECT_NEAR(b.origin_yaw_rad(), 0.3, 1e-12);
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 7; ++c) EXPECT_EQ(b.at({c, r}), g.at({c, r})) << c << "," << r;
}

TEST(RosWire, GridValuesAreThresholdedAsMapServerDoes) {
  nav_msgs::OccupancyGrid m;
  m.info.width = 5;
  m.info.height = 1;
  m.info.resolution = 0.1f;
  m.info.origin.orientation.w = 1.0;
  m.data = {19, 20, 64, 65, -1};
  const planning::OccupancyGrid g = FromRos(m);
  EXPECT_EQ(g.at({0, 0}), planning::Cell::kFree);
  EXPECT_EQ(g.at({1, 0}), planning::Cell::kUnknown);
  EXPECT_EQ(g.at({2, 0}), planning::Cell::kUnknown);
  EXPECT_EQ(g.at({3, 0}), planning::Cell::kOccupied);
  EXPECT_EQ(g.at({4, 0}), planning::Cell::kUnknown);
}

TEST(RosWire, BadGridsAreRefusedNamingTheField) {
  nav_msgs::OccupancyGrid m;
  m.info.width = 2;
  m.info.height = 2;
  m.info.resolution = 0.1f;
  m.data = {0, 0, 0};
  EXPECT_THROW(FromRos(m), std::runtime_error);  // 3 data for 4 cells
  m.data.push_back(0);
  m.info.resolution = NAN;
  try {
    FromRos(m);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("info.resolution"), std::string::npos);
  }
  m.info.resolution = 0.1f;
  m.info.origin.position.x = INFINITY;
  EXPECT_THROW(FromRos(m), std::runtime_error);
  m.info.origin.position.x = 0.0;
  m.info.width = 200000;
  m.info.height = 200000;  // 4e10 cells: refused before anything is allocated
  EXPECT_THROW(FromRos(m), std::runtime_error);
}

TEST(RosWire, ReferenceRoundTripKeepsTimesPositionsAndUnwrappedYaw) {
  std::vector<vehicle::ReferenceState> s(40);
  for (size_t k = 0; k < s.size(); ++k) {  // a circle of radius 2 m at 1 m/s: yaw past pi
    const double t = 0.2 * static_cast<double>(k);
    s[k].t_s = t;
    s[k].x_m = 2.0 * std::sin(t / 2.0);
    s[k].y_m = 2.0 - 2.0 * std::cos(t / 2.0);
    s[k].yaw_rad = t / 2.0;
  }
  const vehicle::ReferenceTrajectory ref(s);
  const ros::Time origin(1000000000, 0);
  const nav_msgs::Path path = ToPath(ref, "map", origin, origin);
  EXPECT_EQ(path.poses[1].header.stamp, ros::Time(1000000000, 200000000));  // exact ns
  const vehicle::ReferenceTrajectory back = ReferenceFromPath(path, origin);
  ASSERT_EQ(back.samples().size(), s.size());
  for (size_t k = 0; k < s.size(); ++k) {
    EXPECT_NEAR(back.samples()[k].t_s, s[k].t_s, 1e-9);
    EXPECT_NEAR(back.samples()[k].x_m, s[k].x_m, 1e-12);
    EXPECT_NEAR(back.samples()[k].yaw_rad, s[k].yaw_rad, 1e-9);
  }
  // Arc length from the chords: 39 chords of 2 * 2 sin(0.05) on the circle.
  EXPECT_NEAR(back.length_m(), 39 * 4.0 * std::sin(0.05), 1e-9);
  EXPECT_NEAR(back.samples()[10].v_mps, 4.0 * std::sin(0.05) / 0.2, 1e-6);
}

TEST(RosWire, ReferenceWithTimesGoingBackIsRefused) {
  nav_msgs::Path p = ToPath(std::vector<Eigen::Vector2d>{{0, 0}, {1, 0}}, "map", ros::Time(5));
  p.poses[0].header.stamp = ros::Time(6);
  EXPECT_THROW(ReferenceFromPath(p, ros::Time(1)), std::runtime_error);
  p.poses[0].header.stamp = ros::Time(4);
  p.poses[1].pose.position.y = NAN;
  EXPECT_THROW(ReferenceFromPath(p, ros::Time(1)), std::runtime_error);
}

TEST(RosWire, ObstaclesRoundTripAndRefusals) {
  const std::vector<navigation::Obstacle> o = {{{1.0, 2.0}, {0.5, -0.25}, 0.3},
                                               {{-3.0, 4.5}, {0.0, 0.0}, 1.25}};
  sensor_msgs::PointCloud2 m = ToRos(o, "map", ros::Time(1));
  const std::vector<navigation::Obstacle> b = ObstaclesFromRos(m);
  ASSERT_EQ(b.size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(b[k].position_m, o[k].position_m);
    EXPECT_EQ(b[k].velocity_mps, o[k].velocity_mps);
    EXPECT_FLOAT_EQ(static_cast<float>(b[k].radius_m), static_cast<float>(o[k].radius_m));
  }
  sensor_msgs::PointCloud2 bad = m;
  const float nan = NAN;
  std::memcpy(bad.data.data() + 4, &nan, 4);  // point 0's y
  EXPECT_THROW(ObstaclesFromRos(bad), std::runtime_error);
  bad = m;
  const float r = 0.0f;
  std::memcpy(bad.data.data() + 20, &r, 4);  // point 0's radius
  EXPECT_THROW(ObstaclesFromRos(bad), std::runtime_error);
  bad = m;
  bad.data.resize(30);  // short data
  EXPECT_THROW(ObstaclesFromRos(bad), std::runtime_error);
  bad = m;
  bad.fields.pop_back();  // no radius
  EXPECT_THROW(ObstaclesFromRos(bad), std::runtime_error);
}

TEST(RosWire, TickRecordRoundTripKeepsTheOutputAndItsEvents) {
  TickRecord r;
  r.stamp = ros::Time(1e9 + 12.5);
  r.reference_revision = 7;
  r.out.mode = navigation::Mode::kSlowed;
  r.out.leg = 2;
  r.out.v_mps = 0.4321;
  r.out.steer_rad = -0.123456789012345;
  r.out.source = "optimal";
  r.out.solve_time_s = 1.5e-5;
  r.out.pose = {3.25, -7.5, 1.0e-3};
  r.out.protective_stop = true;
  navigation::Event e;
  e.t_s = 1e9 + 12.5;
  e.kind = navigation::EventKind::kArrived;
  e.from = navigation::Mode::kTracking;
  e.to = navigation::Mode::kIdle;
  e.leg = 1;
  e.text = "goal 2 reached";
  e.distance_m = 0.21;
  r.out.events = {e, e};
  r.out.events[1].kind = navigation::EventKind::kRoutePlanned;
  const TickRecord b = FromRos(ToRos(r));
  EXPECT_EQ(b.stamp, r.stamp);
  EXPECT_EQ(b.reference_revision, 7);
  EXPECT_EQ(b.out.mode, navigation::Mode::kSlowed);
  EXPECT_EQ(b.out.leg, 2);
  EXPECT_EQ(b.out.v_mps, r.out.v_mps);  // 17 significant digits: exact
  EXPECT_EQ(b.out.steer_rad, r.out.steer_rad);
  EXPECT_EQ(b.out.pose.yaw_rad, r.out.pose.yaw_rad);
  EXPECT_TRUE(b.out.protective_stop);
  ASSERT_EQ(b.out.events.size(), 2u);
  EXPECT_EQ(b.out.events[0].kind, navigation::EventKind::kArrived);
  EXPECT_EQ(b.out.events[1].kind, navigation::EventKind::kRoutePlanned);
  EXPECT_EQ(b.out.events[0].text, "goal 2 reached");
  EXPECT_EQ(b.out.events[0].to, navigation::Mode::kIdle);
  EXPECT_DOUBLE_EQ(b.out.events[0].distance_m, 0.21);
}

TEST(RosWire, TickRecordsThatAreNotAreRefused) {
  TickRecord r;
  r.stamp = ros::Time(3);
  diagnostic_msgs::DiagnosticArray a = ToRos(r);
  a.status[0].values[2].value = "nan";  // v_mps
  EXPECT_THROW(FromRos(a), std::runtime_error);
  a = ToRos(r);
  a.status[0].values[0].value = "flying";  // mode
  EXPECT_THROW(FromRos(a), std::runtime_error);
  a = ToRos(r);
  a.status[0].values.back().value = "3";  // 3 events announced, none given
  EXPECT_THROW(FromRos(a), std::runtime_error);
  EXPECT_THROW(FromRos(diagnostic_msgs::DiagnosticArray()), std::runtime_error);
}

TEST(RosWire, EveryModeAndEventNameReadsBack) {
  for (int k = 0; k <= static_cast<int>(navigation::Mode::kFinished); ++k) {
    const auto m = static_cast<navigation::Mode>(k);
    EXPECT_EQ(ModeOf(navigation::ToString(m)), m);
  }
  for (int k = 0; k <= static_cast<int>(navigation::EventKind::kFinished); ++k) {
    const auto e = static_cast<navigation::EventKind>(k);
    EXPECT_EQ(EventKindOf(navigation::ToString(e)), e);
  }
  EXPECT_FALSE(ModeOf("nope").has_value());
}

TEST(RosParams, ParameterValuesBecomeYamlTheSchemasRead) {
  XmlRpc::XmlRpcValue v;
  v["speed_mps"] = 0.8;
  v["pose_source"] = std::string("external");
  v["vehicle"]["half_width_m"] = 0.5;
  v["controller"]["q"][0] = 1.0;
  v["controller"]["q"][1] = 2;
  v["controller"]["q"][2] = 3.5;
  const std::string yaml = ToYaml(v);
  const navigation::NavigatorConfig c =
      navigation::NavigatorConfigSchema().Parse(yaml, "parameter ~navigator");
  EXPECT_DOUBLE_EQ(c.speed_mps, 0.8);
  EXPECT_EQ(c.pose_source, navigation::PoseSource::kExternal);
  EXPECT_DOUBLE_EQ(c.vehicle.half_width_m, 0.5);
  EXPECT_DOUBLE_EQ(c.controller.q[1], 2.0);
  EXPECT_DOUBLE_EQ(c.controller.q[2], 3.5);
  // A bad value is the schema's error, naming the key.
  v["speed_mps"] = -1.0;
  try {
    navigation::NavigatorConfigSchema().Validate(
        navigation::NavigatorConfigSchema().Parse(ToYaml(v), "parameter ~navigator"));
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("speed_mps"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace strnav::ros_node
