"""Writes an hour of 200 Hz sensor_msgs/msg/Imu (720 000 messages) to an MCAP file, for the
reading-speed and memory figures of docs/logs.md: the Xsens messages of
xsens_tilt_laser_imu.mcap repeated, restamped every 5 ms, with the mcap package's writer.
mcap 1.6.0: python make_big_mcap.py xsens_tilt_laser_imu.mcap big.mcap"""
import struct
import sys

from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

src, dst = sys.argv[1], sys.argv[2]
with open(src, 'rb') as f:
    reader = make_reader(f)
    imu = [(s, c, m.data) for s, c, m in reader.iter_messages(topics=['/imu_data'])]
schema, channel = imu[0][0], imu[0][1]
with open(dst, 'wb') as f:
    w = Writer(f, compression=CompressionType.NONE)
    w.start(profile='ros2', library='accelcal make_big_mcap.py')
    sid = w.register_schema(schema.name, schema.encoding, schema.data)
    cid = w.register_channel(channel.topic, channel.message_encoding, sid)
    for k in range(720_000):
        ns = 1_700_000_000_000_000_000 + k * 5_000_000
        data = bytearray(imu[k % len(imu)][2])
        data[4:12] = struct.pack('<iI', ns // 1_000_000_000, ns % 1_000_000_000)
        w.add_message(cid, log_time=ns, publish_time=ns, data=bytes(data), sequence=k)
    w.finish()
