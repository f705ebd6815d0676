"""A hand-held session written by the formats' own Python writers (issue 25): the same simulated
accelerometer and gyroscope samples as a text log, as a ROS 2 bag in MCAP storage (rosbags'
rosbag2 Writer) and as a ROS 1 bag (rosbags' rosbag1 Writer, chunks plain, bz2 and lz4), all
calibrated by the `accelcal` command. The writers are independent of accelcal's readers, so a
reader that drops, reorders or misreads a message, or takes the record time for the header
stamp, gives a calibration other than the text log's.

The session is written here with numpy from a known truth (seeded, the seed printed):
accelerometer N = K ((E A) + A0) in m/s² with A the specific force in g, gyroscope
raw = K_g (E_g w) + b_g in rad/s, each gyroscope sample the mean rate over the step to the next
sample, as an integrating gyroscope gives it."""

import json
import subprocess

import numpy as np
import pytest

from commands import accelcal_bin
from ros_writers import write_bag, write_mcap

RATE = 100.0
G = 9.81
SEED = 2025
# The header stamps of the first sample: a ROS time well away from zero, as a real recording's.
T0_NS = 1_735_000_000_123_456_789

# The accelerometer in the gauge the fit uses (E upper-triangular, K2 = 0), a MEMS part's
# errors; K in m/s² per g.
ACCEL = {
    "Kx": G * 1.004, "Ky": G * 0.996, "Kz": G * 1.011,
    "A0x": 0.012, "A0y": -0.008, "A0z": 0.02,
    "Exz": 0.003, "Exy": -0.002, "Eyx": 0.004,
}
# The gyroscope: scale (raw per rad/s), bias (rad/s), misalignment (unit diagonal, rad).
GYRO_SCALE = np.array([1.012, 0.993, 1.006])
GYRO_BIAS = np.array([0.019, -0.007, 0.021])
GYRO_E = np.array([[1.0, -0.004, 0.006],
                   [0.003, 1.0, -0.005],
                   [-0.002, 0.007, 1.0]])


def _exp(w):
    """The rotation matrix of the rotation vector w (Rodrigues)."""
    angle = np.linalg.norm(w)
    if angle < 1e-300:
        return np.eye(3)
    k = w / angle
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * kx + (1 - np.cos(angle)) * kx @ kx


def _log(r):
    """The rotation vector of the rotation matrix r (angle below π)."""
    angle = np.arccos(np.clip((np.trace(r) - 1) / 2, -1.0, 1.0))
    v = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    return v * (0.5 if angle < 1e-8 else angle / (2 * np.sin(angle)))


def _random_attitude(rng):
    q = rng.normal(size=4)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def simulated_session(seed, rests=20, rest_s=4.0):
    """A hand-held session: `rests` random attitudes held `rest_s` each, joined by 1–2 s turns
    about a body axis with a smoothstep speed profile. Integer ns stamps at 100 Hz with up to
    0.3 ms of jitter. Returns (stamps_ns, acc m/s², gyro rad/s)."""
    rng = np.random.default_rng(seed)
    attitudes = [_random_attitude(rng) for _ in range(rests)]
    # Segments in time: (start, end, attitude at start, body rotation vector over the segment).
    segments, t = [], 0.0
    for p in range(rests):
        segments.append((t, t + rest_s, attitudes[p], np.zeros(3)))
        t += rest_s
        if p + 1 < rests:
            turn = rng.uniform(1.0, 2.0)
            segments.append((t, t + turn, attitudes[p], _log(attitudes[p].T @ attitudes[p + 1])))
            t += turn
    n = int(t * RATE)
    ns = T0_NS + np.arange(n, dtype=np.int64) * 10_000_000
    ns[1:-1] += rng.integers(-300_000, 300_001, n - 2)
    ts = (ns - ns[0]) / 1e9

    def attitude(t):
        for start, end, r, w in segments:
            if t < end:
                u = min(max((t - start) / (end - start), 0.0), 1.0)
                return r @ _exp(w * u * u * (3 - 2 * u))
        return attitudes[-1]

    rs = [attitude(x) for x in ts]
    up = np.array([0.0, 0.0, 1.0])
    a = np.array([r.T @ up for r in rs])  # the specific force in g, in the body frame
    w = np.zeros((n, 3))
    for j in range(n - 1):
        w[j] = _log(rs[j].T @ rs[j + 1]) / (ts[j + 1] - ts[j])
    k = np.array([ACCEL["Kx"], ACCEL["Ky"], ACCEL["Kz"]])
    a0 = np.array([ACCEL["A0x"], ACCEL["A0y"], ACCEL["A0z"]])
    e = np.array([[1.0, ACCEL["Exz"], ACCEL["Exy"]], [0.0, 1.0, ACCEL["Eyx"]], [0.0, 0.0, 1.0]])
    acc = k * (a @ e.T + a0) + rng.normal(0.0, 0.02, a.shape)
    gyro = GYRO_SCALE * (w @ GYRO_E.T) + GYRO_BIAS + rng.normal(0.0, 2e-3, w.shape)
    return ns, acc, gyro


def write_text(path, ns, acc, gyro):
    """CSV with the times accelcal takes from header stamps: from the first, integer ns over 1e9
    (repr round-trips every float64 exactly)."""
    with open(path, "w") as f:
        f.write("t,ax,ay,az,wx,wy,wz\n")
        for n, a, g in zip(ns, acc, gyro):
            f.write(",".join(repr(float(v)) for v in [(n - ns[0]) / 1e9, *a, *g]) + "\n")


def _latency(ns, seed):
    """Record times 1–3 ms after the stamps: the reader must take the header's."""
    return ns + np.random.default_rng(seed).integers(1_000_000, 3_000_001, len(ns))


def calibrate(path, out):
    run = subprocess.run([accelcal_bin(), "calibrate", str(path), "--unit", "m/s^2", "--g",
                          str(G), "--out", str(out)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    return json.loads(out.read_text()), run.stderr


@pytest.fixture(scope="module")
def session():
    print(f"simulated session seed {SEED}")
    return simulated_session(SEED)


@pytest.fixture(scope="module")
def text_result(session, tmp_path_factory):
    path = tmp_path_factory.mktemp("text") / "session.csv"
    write_text(path, *session)
    cal, _ = calibrate(path, path.with_suffix(".json"))
    return cal


def _without_provenance(cal):
    return {k: v for k, v in cal.items() if k != "provenance"}


def test_the_text_session_recovers_the_truth_within_3_sigma(text_result):
    cal = text_result
    assert cal["model"] == "gauge9"
    assert cal["fit"]["positions"] >= 18, cal["fit"]["positions"]
    for name, truth in ACCEL.items():
        value, sd = cal["coefficients"][name], cal["std"][name]
        assert sd is not None and 0 < sd
        assert abs(value - truth) < 3 * sd, (name, value, truth, sd)
    g = cal["gyroscope"]
    assert g["unit"] == "rad/s"
    for key, truth in [("scale", GYRO_SCALE), ("bias", GYRO_BIAS)]:
        for i in range(3):
            value, sd = g[key][i], g["std"][key][i]
            assert 0 < sd and abs(value - truth[i]) < 3 * sd, (key, i, value, truth[i], sd)
    for i in range(3):
        for j in range(3):
            if i != j:
                value, sd = g["misalignment"][i][j], g["std"]["misalignment"][i][j]
                assert 0 < sd and abs(value - GYRO_E[i, j]) < 3 * sd, (i, j, value, sd)


@pytest.mark.parametrize("storage, compression", [
    ("mcap", None), ("mcap", "zstd"), ("bag", None), ("bag", "BZ2"), ("bag", "LZ4"),
])
def test_a_recorders_file_calibrates_as_the_text_log_to_the_last_bit(session, text_result,
                                                                     tmp_path, storage,
                                                                     compression):
    rosbag2 = pytest.importorskip("rosbags.rosbag2")
    if not hasattr(rosbag2, "StoragePlugin"):
        pytest.skip("these writers need rosbags 0.10.9 or later (its MCAP writer)")
    ns, acc, gyro = session
    if storage == "mcap":
        path = write_mcap(tmp_path / "bag", ns, acc, gyro, zstd=compression == "zstd",
                          record_ns=_latency(ns, 1))
    else:
        path = write_bag(tmp_path / "session.bag", ns, acc, gyro, compression,
                         record_ns=_latency(ns, 2))
    cal, said = calibrate(path, tmp_path / "cal.json")
    assert "topic /imu/data (the only IMU topic" in said, said
    assert f"{len(ns)} samples" in said, said
    # The same float64 values and the same integer-ns stamps: the same result, bit for bit.
    assert _without_provenance(cal) == _without_provenance(text_result)
