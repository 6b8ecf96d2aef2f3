// The layouts below are transcribed by hand from the .msg definitions named in
// message_wire.h (each nested message of fixed size is one kFixed field, its parts in
// the comment); the walk is this project's own.
#include "message_wire.h"

#include <stdexcept>
#include <string>

namespace strnav::estimation::wire {
namespace {

template <std::size_t N>
constexpr Layout Of(const char* type, const Field (&fields)[N]) {
  return {type, fields, N};
}

// std_msgs/Header: uint32 seq, time stamp (uint32 secs, uint32 nsecs), string frame_id.
constexpr Field kHeaderFields[] = {
    {"seq", Kind::kFixed, 4},
    {"stamp", Kind::kFixed, 8},
    {"frame_id", Kind::kString, 0},
};
constexpr Layout kHeader = Of("std_msgs/Header", kHeaderFields);

// Fixed-size parts (float64 each): geometry_msgs/Vector3 and Point x y z (24 bytes),
// Quaternion x y z w (32), Pose = Point + Quaternion (56), Twist = 2 Vector3 (48),
// Transform = Vector3 + Quaternion (56), PoseWithCovariance = Pose + float64[36] (344),
// TwistWithCovariance = Twist + float64[36] (336), a float64[9] covariance (72).
constexpr std::uint32_t kVector3 = 24, kQuaternion = 32, kPose = 56, kTransform = 56,
                        kPoseWithCovariance = 56 + 288, kTwistWithCovariance = 48 + 288,
                        kCovariance3 = 72;

// sensor_msgs/Imu.
constexpr Field kImuFields[] = {
    {"header", Kind::kMessage, 0, &kHeader},
    {"orientation", Kind::kFixed, kQuaternion},
    {"orientation_covariance", Kind::kFixed, kCovariance3},
    {"angular_velocity", Kind::kFixed, kVector3},
    {"angular_velocity_covariance", Kind::kFixed, kCovariance3},
    {"linear_acceleration", Kind::kFixed, kVector3},
    {"linear_acceleration_covariance", Kind::kFixed, kCovariance3},
};

// nav_msgs/Odometry.
constexpr Field kOdometryFields[] = {
    {"header", Kind::kMessage, 0, &kHeader},
    {"child_frame_id", Kind::kString, 0},
    {"pose", Kind::kFixed, kPoseWithCovariance},
    {"twist", Kind::kFixed, kTwistWithCovariance},
};

// sensor_msgs/NavSatFix; status is sensor_msgs/NavSatStatus (int8 status, uint16 service).
constexpr Field kNavSatFixFields[] = {
    {"header", Kind::kMessage, 0, &kHeader},
    {"status", Kind::kFixed, 3},
    {"latitude, longitude, altitude", Kind::kFixed, 24},
    {"position_covariance", Kind::kFixed, kCovariance3},
    {"position_covariance_type", Kind::kFixed, 1},
};

// sensor_msgs/LaserScan: float32 angle_min, angle_max, angle_increment, time_increment,
// scan_time, range_min, range_max; float32[] ranges, intensities.
constexpr Field kLaserScanFields[] = {
    {"header", Kind::kMessage, 0, &kHeader},
    {"angle_min .. range_max", Kind::kFixed, 7 * 4},
    {"ranges", Kind::kArray, 4},
    {"intensities", Kind::kArray, 4},
};

// sensor_msgs/PointField: string name, uint32 offset, uint8 datatype, uint32 count.
constexpr Field kPointFieldFields[] = {
    {"name", Kind::kString, 0},
    {"offset", Kind::kFixed, 4},
    {"datatype", Kind::kFixed, 1},
    {"count", Kind::kFixed, 4},
};
constexpr Layout kPointField = Of("sensor_msgs/PointField", kPointFieldFields);

// sensor_msgs/PointCloud2: uint32 height, width; PointField[] fields; bool is_bigendian;
// uint32 point_step, row_step; uint8[] data; bool is_dense.
constexpr Field kPointCloud2Fields[] = {
    {"header", Kind::kMessage, 0, &kHeader},
    {"height, width", Kind::kFixed, 8},
    {"fields", Kind::kMessages, 0, &kPointField},
    {"is_bigendian", Kind::kFixed, 1},
    {"point_step, row_step", Kind::kFixed, 8},
    {"data", Kind::kArray, 1},
    {"is_dense", Kind::kFixed, 1},
};

// geometry_msgs/TransformStamped: Header header, string child_frame_id, Transform transform.
constexpr Field kTransformStampedFields[] = {
    {"header", Kind::kMessage, 0, &kHeader},
    {"child_frame_id", Kind::kString, 0},
    {"transform", Kind::kFixed, kTransform},
};
constexpr Layout kTransformStamped = Of("geometry_msgs/TransformStamped", kTransformStampedFields);

// tf2_msgs/TFMessage: geometry_msgs/TransformStamped[] transforms.
constexpr Field kTfMessageFields[] = {
    {"transforms", Kind::kMessages, 0, &kTransformStamped},
};

// geometry_msgs/PoseStamped and PoseWithCovarianceStamped: Header header, then the pose.
constexpr Field kPoseStampedFields[] = {
    {"header", Kind::kMessage, 0, &kHeader},
    {"pose", Kind::kFixed, kPose},
};
constexpr Field kPoseWithCovarianceStampedFields[] = {
    {"header", Kind::kMessage, 0, &kHeader},
    {"pose", Kind::kFixed, kPoseWithCovariance},
};

std::uint32_t Le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

// Where the walk is: the chain of fields (and element indices) from the message down,
// spelled out only for an error.
struct Where {
  const Where* parent;
  const char* field;
  long index;  // the element of the parent's array, -1 for none
};

std::string Path(const Where* w) {
  std::string path;
  for (; w != nullptr; w = w->parent) {
    std::string part = w->field;
    if (w->index >= 0) part += "[" + std::to_string(w->index) + "]";
    path = path.empty() ? part : part + "." + path;
  }
  return path;
}

class Walk {
 public:
  Walk(const std::uint8_t* data, std::uint64_t size) : data_(data), size_(size) {}

  std::uint64_t at() const { return at_; }

  void Message(const Layout& layout, const Where* parent) {
    for (std::size_t k = 0; k < layout.count; ++k) {
      const Field& f = layout.fields[k];
      const Where here{parent, f.name, -1};
      switch (f.kind) {
        case Kind::kFixed:
          Need(f.bytes, here, std::to_string(f.bytes) + " bytes");
          at_ += f.bytes;
          break;
        case Kind::kString: {
          const std::uint32_t n = Count(here);
          Need(n, here, "a string of " + std::to_string(n) + " bytes");
          at_ += n;
          break;
        }
        case Kind::kArray: {
          const std::uint32_t n = Count(here);
          const std::uint64_t bytes = static_cast<std::uint64_t>(n) * f.bytes;
          Need(bytes, here,
               std::to_string(n) + " elements of " + std::to_string(f.bytes) + " bytes");
          at_ += bytes;
          break;
        }
        case Kind::kMessage:
          Message(*f.layout, &here);
          break;
        case Kind::kMessages: {
          const std::uint32_t n = Count(here);
          const std::uint64_t least = LeastSize(*f.layout);
          Need(static_cast<std::uint64_t>(n) * least, here,
               std::to_string(n) + " elements (" + f.layout->type + ") of at least " +
                   std::to_string(least) + " bytes");
          for (std::uint32_t e = 0; e < n; ++e) {
            const Where element{parent, f.name, static_cast<long>(e)};
            Message(*f.layout, &element);
          }
          break;
        }
      }
    }
  }

 private:
  // The uint32 length prefix of a string or an array.
  std::uint32_t Count(const Where& here) {
    Need(4, here, "a 4-byte length");
    const std::uint32_t n = Le32(data_ + at_);
    at_ += 4;
    return n;
  }

  void Need(std::uint64_t bytes, const Where& here, const std::string& what) const {
    if (bytes <= size_ - at_) return;
    throw std::runtime_error("field '" + Path(&here) + "' holds " + what + ", but " +
                             std::to_string(size_ - at_) + " of the message's " +
                             std::to_string(size_) + " bytes remain (a corrupt message)");
  }

  const std::uint8_t* data_;
  std::uint64_t size_;
  std::uint64_t at_ = 0;
};

}  // namespace

const Layout kImu = Of("sensor_msgs/Imu", kImuFields);
const Layout kOdometry = Of("nav_msgs/Odometry", kOdometryFields);
const Layout kNavSatFix = Of("sensor_msgs/NavSatFix", kNavSatFixFields);
const Layout kLaserScan = Of("sensor_msgs/LaserScan", kLaserScanFields);
const Layout kPointCloud2 = Of("sensor_msgs/PointCloud2", kPointCloud2Fields);
const Layout kTfMessage = Of("tf2_msgs/TFMessage", kTfMessageFields);
const Layout kPoseStamped = Of("geometry_msgs/PoseStamped", kPoseStampedFields);
const Layout kPoseWithCovarianceStamped =
    Of("geometry_msgs/PoseWithCovarianceStamped", kPoseWithCovarianceStampedFields);

std::uint64_t LeastSize(const Layout& layout) {
  std::uint64_t bytes = 0;
  for (std::size_t k = 0; k < layout.count; ++k) {
    const Field& f = layout.fields[k];
    switch (f.kind) {
      case Kind::kFixed:
        bytes += f.bytes;
        break;
      case Kind::kMessage:
        bytes += LeastSize(*f.layout);
        break;
      case Kind::kString:
      case Kind::kArray:
      case Kind::kMessages:
        bytes += 4;
        break;
    }
  }
  return bytes;
}

void CheckMessage(const Layout& layout, const std::uint8_t* data, std::size_t size) {
  Walk walk(data, size);
  walk.Message(layout, nullptr);
  if (walk.at() != size) {
    throw std::runtime_error(std::to_string(size - walk.at()) + " bytes follow the last field of " +
                             layout.type + " (its fields end at byte " + std::to_string(walk.at()) +
                             " of " + std::to_string(size) + "; a corrupt message)");
  }
}

}  // namespace strnav::estimation::wire
