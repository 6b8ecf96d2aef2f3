// RunEkfOnBag: the EKF over a ROS1 bag's odometry and IMU topics (see ekf_bag.h).
#include "strnav/estimation/ekf_bag.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "bag_screen.h"
#include "strnav/estimation/bag_reader.h"

namespace strnav::estimation {

EkfRunResult RunEkfOnBag(const std::string& bag_path, const EkfConfig& config) {
  const BagReader bag(bag_path);
  EkfMeasurements make(config);
  std::vector<EkfMeasurement> all;
  screen::Skipped skipped;
  // A header stamp far from the bag's record time (zero, random, shifted) is left out,
  // and so is a message with a non-finite or absurd value (EkfMeasurements).
  auto take = [&](double stamp, double record, const std::string& topic, size_t i,
                  const auto& measure) {
    if (const std::string why = screen::Stamp(stamp, record); !why.empty())
      return skipped.Add(topic, i, why);
    std::string why;
    if (const std::optional<EkfMeasurement> m = measure(&why)) {
      all.push_back(*m);
    } else {
      skipped.Add(topic, i, why);
    }
  };
  for (size_t k = 0; k < config.sensors.size(); ++k) {
    const EkfSensorConfig& s = config.sensors[k];
    std::vector<double> record;
    if (s.kind == EkfSensorConfig::Kind::kOdometry) {
      const std::vector<msg::Odometry> odometry = bag.ReadOdometry(s.topic, &record);
      for (size_t i = 0; i < odometry.size(); ++i) {
        take(odometry[i].header.stamp_s, record[i], s.topic, i,
             [&](std::string* why) { return make.FromOdometry(k, odometry[i], why); });
      }
    } else {
      const std::vector<msg::Imu> imu = bag.ReadImu(s.topic, &record);
      for (size_t i = 0; i < imu.size(); ++i) {
        take(imu[i].header.stamp_s, record[i], s.topic, i,
             [&](std::string* why) { return make.FromImu(k, imu[i], why); });
      }
    }
  }
  std::stable_sort(all.begin(), all.end(),
                   [](const EkfMeasurement& a, const EkfMeasurement& b) { return a.t_s < b.t_s; });
  EkfRunResult r = RunEkfOnMeasurements(all, config);
  r.skipped = skipped.count;
  r.first_skipped = skipped.first;
  return r;
}

}  // namespace strnav::estimation
