"""Writes the recorded-file reading benchmark of docs/logs.md: one hour of a static IMU at 200 Hz
(720 000 sensor_msgs/Imu messages) by rosbags' own writers (independent of accelcal's readers,
through python/tests/ros_writers.py), and the same samples as a text log:

    python write_hour_bags.py DIR      (needs numpy and rosbags >= 0.10.9)

gives DIR/hour_mcap/hour_mcap.mcap (chunks uncompressed), DIR/hour_zstd/hour_zstd.mcap (zstd),
DIR/hour.bag (uncompressed), DIR/hour_lz4.bag (lz4) and DIR/hour.csv, timed with
`accelcal noise FILE --unit m/s^2 --gyro-unit rad/s`."""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "python" / "tests"))
from ros_writers import write_bag, write_mcap  # noqa: E402

RATE = 200
N = 3600 * RATE
T0_NS = 1_735_000_000_000_000_000


def samples(seed=7):
    """Static: gravity on z with 0.02 m/s² of white noise, a gyroscope bias with 2 mrad/s."""
    rng = np.random.default_rng(seed)
    ns = T0_NS + np.arange(N, dtype=np.int64) * (1_000_000_000 // RATE)
    acc = np.array([0.05, -0.03, 9.81]) + rng.normal(0.0, 0.02, (N, 3))
    gyro = np.array([0.01, -0.004, 0.002]) + rng.normal(0.0, 2e-3, (N, 3))
    return ns, acc, gyro


def main(out):
    out.mkdir(parents=True, exist_ok=True)
    ns, acc, gyro = samples()
    write_mcap(out / "hour_mcap", ns, acc, gyro)
    write_mcap(out / "hour_zstd", ns, acc, gyro, zstd=True)
    write_bag(out / "hour.bag", ns, acc, gyro)
    write_bag(out / "hour_lz4.bag", ns, acc, gyro, "LZ4")
    t = (ns - ns[0]) / 1e9
    np.savetxt(out / "hour.csv", np.column_stack([t, acc, gyro]), fmt="%.17g", delimiter=",",
               header="t,ax,ay,az,wx,wy,wz", comments="")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: write_hour_bags.py DIR")
    main(Path(sys.argv[1]))
