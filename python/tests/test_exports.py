"""The exports loaded by their targets' own readers (issue 23): PyYAML for Kalibr (the reader
Kalibr uses), pymavlink's parameter-file reader for ArduPilot; the loaded numbers put through
each target's model and compared with `accelcal apply` on the same 15 969 readings of imu0.
"""

import re
import subprocess

import numpy as np
import pytest
import yaml
from pymavlink import mavparm

from commands import REPO, accelcal_bin

IMU0 = REPO / "data" / "mpu9150" / "imu0.log"


def run(args, cwd):
    return subprocess.run([accelcal_bin(), *args], cwd=cwd, capture_output=True, text=True)


@pytest.fixture(scope="module")
def imu0(tmp_path_factory):
    """A folder with imu0's calibration (accelerometer and gyroscope, m/s² and rad/s), the raw
    readings and `accelcal apply`'s calibrated ones."""
    d = tmp_path_factory.mktemp("imu0")
    o = run(["calibrate", str(IMU0), "--rate", "100", "--unit", "m/s^2", "--g", "9.81",
             "--out", "cal.json"], d)
    assert o.returncode == 0, o.stderr
    o = run(["apply", "cal.json", str(IMU0), "--rate", "100", "--out", "applied.csv"], d)
    assert o.returncode == 0, o.stderr
    raw = np.loadtxt(IMU0)
    with open(d / "applied.csv") as f:
        names = f.readline().strip().split(",")
    applied = np.loadtxt(d / "applied.csv", delimiter=",", skiprows=1)
    col = {n: applied[:, names.index(n)] for n in names}
    return {
        "dir": d,
        "raw_a": raw[:, :3], "raw_w": raw[:, 3:6],
        "a": np.stack([col["ax"], col["ay"], col["az"]], 1),
        "w": np.stack([col["wx"], col["wy"], col["wz"]], 1),
    }


def floats(rows):
    """The matrix (or vector) `rows`, checking that YAML gave every entry as a float."""
    flat = [v for r in rows for v in (r if isinstance(r, list) else [r])]
    assert all(type(v) is float for v in flat), rows
    return np.array(rows)


def test_kalibr_file_loads_in_pyyaml_as_floats_that_give_applys_readings(imu0):
    d = imu0["dir"]
    o = run(["export", "cal.json", "--to", "kalibr", "--out", "imu.yaml"], d)
    assert o.returncode == 0, o.stderr
    imu = yaml.safe_load(open(d / "imu.yaml"))["imu0"]
    acc, gyro = imu["accelerometers"], imu["gyroscopes"]
    m, q = floats(acc["M"]), floats(acc["accelcal_q"])
    b = floats(imu["accelcal_bias"])
    for key in ["M", "A", "C_gyro_i"]:
        floats(gyro[key])
    assert m.shape == (3, 3) and np.all(np.triu(m, 1) == 0)
    # Kalibr's model a_meas = M·a_imu + b, with a_imu = Q·a in accelcal's calibrated frame.
    a_imu = np.linalg.solve(m, (imu0["raw_a"] - b).T).T
    assert len(a_imu) == 15969
    np.testing.assert_allclose(a_imu, imu0["a"] @ q.T, rtol=0, atol=1e-12)
    # w_meas = M_g·C_gyro_i·w_imu + b_g (rad/s), with w_imu = Q·w.
    mg, c = floats(gyro["M"]), floats(gyro["C_gyro_i"])
    bg = floats(imu["accelcal_gyro_bias"])
    w_imu = np.linalg.solve(mg @ c, (imu0["raw_w"] - bg).T).T
    np.testing.assert_allclose(w_imu, imu0["w"] @ q.T, rtol=0, atol=1e-13)


def test_ardupilot_file_loads_in_pymavlink_with_the_values_written(imu0):
    d = imu0["dir"]
    o = run(["export", "cal.json", "--to", "ardupilot", "--out", "ap.parm"], d)
    assert o.returncode == 0, o.stderr
    params = mavparm.MAVParmDict()
    assert params.load(str(d / "ap.parm"))
    written = {}
    for line in open(d / "ap.parm"):
        if not line.startswith("#"):
            name, value = line.strip().split(",")
            written[name] = float(value)
    assert sorted(written) == sorted(params.keys())
    assert len(written) == 9
    for name, value in written.items():
        assert params[name] == value, name

    def vec(name):
        return np.array([params[f"{name}_{axis}"] for axis in "XYZ"])

    # ArduPilot's per-axis model drops the misalignment: the error left is at most what the
    # warning says for 1 g, in proportion to |a| (the model is linear), plus float rounding.
    a = (imu0["raw_a"] - vec("INS_ACCOFFS")) * vec("INS_ACCSCAL")
    said_mg = float(re.search(r"misalignment .* up to ([0-9.]+) mg", o.stderr).group(1))
    # The error per g of |a|, in mg.
    err_mg = np.linalg.norm(a - imu0["a"], axis=1) / np.linalg.norm(imu0["a"], axis=1) * 1e3
    assert err_mg.max() <= said_mg + 1e-3
    assert err_mg.max() > 0.5 * said_mg
    # The gyroscope's offsets are its bias in rad/s: at rest the readings minus them are
    # apply's rates up to the dropped scale and misalignment.
    w = imu0["raw_w"] - vec("INS_GYROFFS")
    said_deg_h = float(re.search(r"gyroscope .* up to ([0-9.]+) °/h", o.stderr).group(1))
    rate_deg_s = np.degrees(np.linalg.norm(imu0["w"], axis=1))
    err_deg_h = np.degrees(np.linalg.norm(w - imu0["w"], axis=1)) * 3600
    assert np.all(err_deg_h <= said_deg_h * rate_deg_s + 1.0)
