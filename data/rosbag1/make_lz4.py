"""Writes xsens_imu_lz4.bag: /imu_data and /magnetic_vector of plotjuggler_tilt_laser_xsens.bag,
and /imu_data's messages once more on /imu_copy, in lz4 chunks, with rosbags' writer
(independent of accelcal's reader). rosbags 0.11.9: python make_lz4.py SRC.bag DST.bag"""
import sys
from pathlib import Path

from rosbags.rosbag1 import Reader, Writer

src, dst = Path(sys.argv[1]), Path(sys.argv[2])
writer = Writer(dst)
writer.set_compression(Writer.CompressionFormat.LZ4)
with Reader(src) as reader, writer:
    out = {}
    for c in reader.connections:
        names = {'/imu_data': ['/imu_data', '/imu_copy'], '/magnetic_vector': ['/magnetic_vector']}
        for name in names.get(c.topic, []):
            out.setdefault(c.id, []).append(
                writer.add_connection(name, c.msgtype, msgdef=c.msgdef.data, md5sum=c.digest))
    for c, t, raw in reader.messages():
        for conn in out.get(c.id, []):
            writer.write(conn, t, raw)
