"""IMU samples written as a recorder writes them, by rosbags' own writers (independent of
accelcal's readers): a ROS 2 bag in MCAP storage and a ROS 1 bag of sensor_msgs/Imu on
/imu/data, header stamps from integer ns. Shared by test_recorded_writers.py and the benchmark
script crates/accelcal/benches/write_hour_bags.py. Needs rosbags >= 0.10.9 (its MCAP writer)."""

import numpy as np

TOPIC = "/imu/data"
IMU = "sensor_msgs/msg/Imu"


def _messages(store, ns, acc, gyro, ros1):
    """The Imu message of each sample; the orientation marked unfilled (covariance -1),
    as an IMU driver without a filter publishes it."""
    t = store.types
    for j in range(len(ns)):
        n = int(ns[j])
        stamp = t["builtin_interfaces/msg/Time"](sec=n // 10**9, nanosec=n % 10**9)
        header = (t["std_msgs/msg/Header"](seq=j, stamp=stamp, frame_id="imu_link") if ros1
                  else t["std_msgs/msg/Header"](stamp=stamp, frame_id="imu_link"))
        a, g = acc[j], gyro[j]
        yield t[IMU](
            header=header,
            orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
            orientation_covariance=np.array([-1.0] + [0.0] * 8),
            angular_velocity=t["geometry_msgs/msg/Vector3"](x=g[0], y=g[1], z=g[2]),
            angular_velocity_covariance=np.zeros(9),
            linear_acceleration=t["geometry_msgs/msg/Vector3"](x=a[0], y=a[1], z=a[2]),
            linear_acceleration_covariance=np.zeros(9),
        )


def _record_times(ns, record_ns):
    return ns if record_ns is None else record_ns


def write_mcap(folder, ns, acc, gyro, zstd=False, record_ns=None):
    """A rosbag2 folder in MCAP storage (chunks zstd-compressed when `zstd`), each message
    recorded at `record_ns` (default: its stamp); the path of its .mcap file."""
    from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    writer = Writer(folder, version=9, storage_plugin=StoragePlugin.MCAP)
    if zstd:
        writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
    with writer:
        conn = writer.add_connection(TOPIC, IMU, typestore=store)
        for rec, m in zip(_record_times(ns, record_ns),
                          _messages(store, ns, acc, gyro, ros1=False)):
            writer.write(conn, int(rec), store.serialize_cdr(m, IMU))
    (mcap,) = folder.glob("*.mcap")
    return mcap


def write_bag(path, ns, acc, gyro, compression=None, record_ns=None):
    """A ROS 1 bag, chunks compressed by `compression` ("BZ2", "LZ4" or None), each message
    recorded at `record_ns` (default: its stamp); its path."""
    from rosbags.rosbag1 import Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS1_NOETIC)
    writer = Writer(path)
    if compression:
        writer.set_compression(getattr(Writer.CompressionFormat, compression))
    with writer:
        conn = writer.add_connection(TOPIC, IMU, typestore=store)
        for rec, m in zip(_record_times(ns, record_ns),
                          _messages(store, ns, acc, gyro, ros1=True)):
            writer.write(conn, int(rec), store.serialize_ros1(m, IMU))
    return path
