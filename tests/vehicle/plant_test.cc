#include "strnav/vehicle/plant.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "error_of.h"

namespace strnav::vehicle {
namespace {

std::string Shipped(const std::string& name) {
  return std::string(STRNAV_SOURCE_DIR) + "/data/configs/profile_" + name + ".yaml";
}

void ExpectSameProfile(const Profile& a, const Profile& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.plant.model, b.plant.model);
  EXPECT_DOUBLE_EQ(a.plant.wheelbase_scale, b.plant.wheelbase_scale);
  EXPECT_DOUBLE_EQ(a.plant.actuators.steer_tau_s, b.plant.actuators.steer_tau_s);
  EXPECT_DOUBLE_EQ(a.plant.actuators.steer_rate_limit_radps,
                   b.plant.actuators.steer_rate_limit_radps);
  EXPECT_DOUBLE_EQ(a.plant.actuators.steer_offset_rad, b.plant.actuators.steer_offset_rad);
  EXPECT_DOUBLE_EQ(a.plant.actuators.speed_tau_s, b.plant.actuators.speed_tau_s);
  EXPECT_DOUBLE_EQ(a.plant.actuators.max_accel_mps2, b.plant.actuators.max_accel_mps2);
  EXPECT_DOUBLE_EQ(a.plant.delay_s, b.plant.delay_s);
  EXPECT_DOUBLE_EQ(a.plant.dynamics.mass_kg, b.plant.dynamics.mass_kg);
  EXPECT_DOUBLE_EQ(a.plant.dynamics.yaw_inertia_kgm2, b.plant.dynamics.yaw_inertia_kgm2);
  EXPECT_DOUBLE_EQ(a.plant.dynamics.cornering_stiffness_front_npr,
                   b.plant.dynamics.cornering_stiffness_front_npr);
  EXPECT_EQ(a.feedback.source, b.feedback.source);
  EXPECT_DOUBLE_EQ(a.feedback.position_sigma_m, b.feedback.position_sigma_m);
  EXPECT_DOUBLE_EQ(a.feedback.yaw_sigma_rad, b.feedback.yaw_sigma_rad);
}

TEST(Profile, ShippedFilesEqualTheBuiltInProfiles) {
  ExpectSameProfile(LoadProfile(Shipped("ideal")), IdealProfile());
  ExpectSameProfile(LoadProfile(Shipped("realistic")), RealisticProfile());
}

std::string ProfileError(const std::string& text) {
  return test::ErrorOf(text, "strnav_profile_test.yaml",
                       [](const std::string& f) { LoadProfile(f); });
}

TEST(Profile, BadFilesNameKeyAndLine) {
  EXPECT_NE(ProfileError("name: x\nplant:\n  delay: 0.1\n").find(":3: plant.delay: unknown key"),
            std::string::npos);
  EXPECT_NE(ProfileError("plant:\n  delay_s: -0.1\n").find(":2: plant.delay_s: -0.1 is not >= 0"),
            std::string::npos);
  EXPECT_NE(ProfileError("plant:\n  mass_kg: .nan\n").find("plant.mass_kg: .nan is not a finite"),
            std::string::npos);
  EXPECT_NE(ProfileError("plant:\n  model: bicycle\n").find("not one of kinematic|dynamic"),
            std::string::npos);
  EXPECT_NE(ProfileError("feedback: 3\n").find(":1: feedback: expected a mapping"),
            std::string::npos);
  EXPECT_NE(ProfileError("plant: {mass_kg: 0}\n").find("plant.mass_kg: 0 is not > 0"),
            std::string::npos);
}

TEST(Plant, IdealPlantIsTheKinematicBicycle) {
  AckermannParams nominal;
  Plant plant(IdealProfile().plant, nominal, 0.01);
  plant.Reset({1.0, 2.0, 0.3});
  Pose2 expected{1.0, 2.0, 0.3};
  for (int i = 0; i < 300; ++i) {
    plant.Step(1.2, 0.25);
    expected = KinematicStep(nominal, expected, 1.2, 0.25, 0.01);
  }
  EXPECT_NEAR(plant.state().pose.x_m, expected.x_m, 1e-12);
  EXPECT_NEAR(plant.state().pose.y_m, expected.y_m, 1e-12);
  EXPECT_NEAR(plant.state().pose.yaw_rad, expected.yaw_rad, 1e-12);
  EXPECT_NEAR(plant.state().t_s, 3.0, 1e-9);
  // On the circle the centripetal acceleration is v^2 kappa, pointing left.
  const double kappa = std::tan(0.25) / nominal.wheelbase_m;
  EXPECT_NEAR(plant.state().accel_y_mps2, 1.2 * 1.2 * kappa, 1e-3);
  EXPECT_NEAR(plant.state().accel_x_mps2, 0.0, 1e-3);
}

TEST(Plant, RealisticPlantDelaysLagsAndSlips) {
  AckermannParams nominal;
  const Profile prof = RealisticProfile();
  const double dt = 0.005;
  Plant plant(prof.plant, nominal, dt);
  EXPECT_NEAR(plant.geometry().wheelbase_m, 0.65 * 1.05, 1e-12);
  plant.Reset({});
  // Nothing moves during the 0.1 s delay (20 steps).
  for (int i = 0; i < 20; ++i) plant.Step(1.0, 0.0);
  EXPECT_EQ(plant.state().v_mps, 0.0);
  plant.Step(1.0, 0.0);
  EXPECT_GT(plant.state().v_mps, 0.0);
  // The acceleration limit binds first: 1.5 m/s^2.
  EXPECT_LE(plant.state().v_mps, 1.5 * dt + 1e-12);
  for (int i = 0; i < 2000; ++i) plant.Step(1.5, 0.3);
  // Steady turn: the steering reaches command + offset; the dynamic model slips
  // outwards, so the yaw rate is below the kinematic one of the plant's geometry.
  EXPECT_NEAR(plant.state().steer_rad, 0.31, 1e-6);
  const double r_kin = 1.5 * std::tan(0.31) / plant.geometry().wheelbase_m;
  EXPECT_LT(plant.state().yaw_rate_radps, r_kin);
  EXPECT_GT(plant.state().yaw_rate_radps, 0.7 * r_kin);
  EXPECT_GT(std::abs(plant.state().lateral_velocity_mps), 1e-3);
}

TEST(Plant, RejectsABadStep) {
  EXPECT_THROW(Plant(IdealProfile().plant, AckermannParams{}, 0.0), std::invalid_argument);
  EXPECT_THROW(Plant(IdealProfile().plant, AckermannParams{}, NAN), std::invalid_argument);
}

}  // namespace
}  // namespace strnav::vehicle
