// Parameters of the strnav ROS nodes from the parameter server, with the same keys,
// units, ranges and error messages as strnav's YAML configs (strnav/common/params.h):
// a parameter namespace is turned into YAML text and read by the config's schema.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <ros/node_handle.h>

#include "strnav/navigation/navigator.h"

namespace strnav::ros_node {

/// YAML (flow style) for a parameter value: a struct is a mapping, an array a
/// sequence. Throws std::runtime_error for a value that is not a number, a boolean, a
/// string, an array or a struct.
std::string ToYaml(const XmlRpc::XmlRpcValue& v);

/// The navigator's config: the defaults, then the YAML file named by `~config` (if
/// set), then the keys under `~navigator` (the same keys: speed_mps, margin_m,
/// pose_source, vehicle/..., controller/..., localizer/...). Throws
/// std::invalid_argument or std::runtime_error naming the parameter and key.
navigation::NavigatorConfig LoadNavigatorParams(const ros::NodeHandle& pnh);

/// A number parameter within [lo, hi] (`unit` for the message); `fallback` when unset.
/// Throws std::runtime_error naming the parameter for a value that is not a number or
/// out of range.
double NumberParam(const ros::NodeHandle& pnh, const std::string& name, double fallback, double lo,
                   double hi, const char* unit);
/// A list of points: [[x, y], ...] or a flat [x1, y1, x2, y2, ...] (m, finite, within
/// 1e6 m). Empty when unset.
std::vector<Eigen::Vector2d> PointListParam(const ros::NodeHandle& pnh, const std::string& name);
/// A pose [x, y, yaw] (m, m, rad); nullopt when unset.
std::optional<vehicle::Pose2> PoseParam(const ros::NodeHandle& pnh, const std::string& name);

}  // namespace strnav::ros_node
