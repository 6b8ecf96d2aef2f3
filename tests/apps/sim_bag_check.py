"""Reads a bag written by `strnav sim --record` with Debian's python3-rosbag and checks
its topics, counts and the PointCloud2 layout (vehicle/include/strnav/vehicle/bag_layout.h).
Usage: sim_bag_check.py BAG DURATION_S. Exit 77 (skipped) when rosbag is not importable."""
import struct
import sys

try:
    import rosbag
except ImportError:
    print("skip: python3 cannot import rosbag")
    sys.exit(77)

bag_path, duration = sys.argv[1], float(sys.argv[2])
with rosbag.Bag(bag_path) as bag:
    info = bag.get_type_and_topic_info().topics
    counts = {t: info[t].message_count for t in info}
    types = {t: info[t].msg_type for t in info}
    expected_types = {"/scan": "sensor_msgs/LaserScan", "/points": "sensor_msgs/PointCloud2",
                      "/tf_static": "tf2_msgs/TFMessage"}
    errors = []
    for topic, msg_type in expected_types.items():
        if types.get(topic) != msg_type:
            errors.append(f"{topic}: type {types.get(topic)}, expected {msg_type}")
    # box_room: 10 Hz LiDARs, one static transform message.
    for topic, n in (("/scan", round(10 * duration)), ("/points", round(10 * duration)),
                     ("/tf_static", 1)):
        if counts.get(topic) != n:
            errors.append(f"{topic}: {counts.get(topic)} messages, expected {n}")
    for _, msg, _ in bag.read_messages(topics=["/points"]):
        names = [(f.name, f.offset, f.datatype) for f in msg.fields]
        want = [("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("intensity", 12, 7), ("ring", 16, 4),
                ("time", 18, 7)]
        if names != want or msg.point_step != 22:
            errors.append(f"/points fields {names}, point_step {msg.point_step}")
        times = [struct.unpack_from("<f", msg.data, k * 22 + 18)[0] for k in range(msg.width)]
        if not times or min(times) < 0 or max(times) >= 0.1:
            errors.append("/points: per-point times outside [0, 0.1)")
        break
for e in errors:
    print("FAIL:", e)
print("python rosbag check:", "ok" if not errors else f"{len(errors)} errors", counts)
sys.exit(1 if errors else 0)
