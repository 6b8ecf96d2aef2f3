// The ROS 1 wire layouts of the messages BagReader reads, and a walk that checks a
// message's serialized bytes against its layout before librosbag deserializes them
// (librosbag's deserializer resizes each string and variable-length array to the length
// prefix it reads, so one corrupted prefix asks for gigabytes before the stream overrun
// is noticed).
//
// The layouts are written by hand from the message definitions (the .msg files of
// std_msgs, geometry_msgs, sensor_msgs, nav_msgs and tf2_msgs: std_msgs/Header.msg,
// sensor_msgs/Imu.msg, NavSatFix.msg, NavSatStatus.msg, LaserScan.msg, PointCloud2.msg,
// PointField.msg, nav_msgs/Odometry.msg, geometry_msgs/TransformStamped.msg,
// PoseStamped.msg, PoseWithCovarianceStamped.msg, tf2_msgs/TFMessage.msg) and the ROS 1
// serialization (wiki.ros.org/msg, "Serialization"): little-endian, fields in order,
// nested messages inline, fixed-size arrays inline, a string or a variable-length array
// as a uint32 count then its elements. No ROS header is included here.
#pragma once

#include <cstddef>
#include <cstdint>

namespace strnav::estimation::wire {

struct Layout;

enum class Kind {
  kFixed,     ///< `bytes` bytes (primitives, fixed arrays, messages of fixed size)
  kString,    ///< uint32 length, then that many bytes
  kArray,     ///< uint32 count, then count elements of `bytes` bytes each
  kMessage,   ///< a nested message of variable size (`layout`)
  kMessages,  ///< uint32 count, then count messages of `layout`
};

struct Field {
  const char* name;
  Kind kind;
  std::uint32_t bytes;             ///< kFixed: its size; kArray: one element's size
  const Layout* layout = nullptr;  ///< kMessage, kMessages: the element's layout
};

/// A message type's fields in serialization order.
struct Layout {
  const char* type;
  const Field* fields;
  std::size_t count;
};

extern const Layout kImu;                        ///< sensor_msgs/Imu
extern const Layout kOdometry;                   ///< nav_msgs/Odometry
extern const Layout kNavSatFix;                  ///< sensor_msgs/NavSatFix
extern const Layout kLaserScan;                  ///< sensor_msgs/LaserScan
extern const Layout kPointCloud2;                ///< sensor_msgs/PointCloud2
extern const Layout kTfMessage;                  ///< tf2_msgs/TFMessage (and tf/tfMessage)
extern const Layout kPoseStamped;                ///< geometry_msgs/PoseStamped
extern const Layout kPoseWithCovarianceStamped;  ///< geometry_msgs/PoseWithCovarianceStamped

/// The least serialized size of a message of `layout` (its strings and arrays empty).
std::uint64_t LeastSize(const Layout& layout);

/// Walks `size` bytes as one message of `layout`. Throws std::runtime_error naming the
/// field (e.g. "field 'transforms[2].header.frame_id'") when a length prefix or a field
/// runs past the end, when a count times the least size of one element exceeds the
/// bytes that remain, or when bytes follow the last field. Its work is linear in the
/// number of nested messages; it allocates nothing unless it throws.
void CheckMessage(const Layout& layout, const std::uint8_t* data, std::size_t size);

}  // namespace strnav::estimation::wire
