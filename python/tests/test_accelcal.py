"""Tests of the Python package against simulated truth and against the `accelcal` command.

The simulated sensor is written here with numpy, from the model's equation
N_i = K_i ((E A)_i + A0_i) + K2_i A_i^2, independently of the Rust code.
"""

import json
import subprocess
import warnings

import numpy as np
import pytest

import accelcal
from commands import REPO, accelcal_bin

RATE = 100.0
G = 9.80655

# A truth already in the gauge the fit uses (E upper-triangular, K2 = 0), so the fitted
# coefficients compare with it directly.
TRUTH = {
    "Kx": 1.004, "Ky": 0.996, "Kz": 1.011,
    "A0x": 0.012, "A0y": -0.008, "A0z": 0.02,
    "Exz": 0.003, "Exy": -0.002, "Eyx": 0.004,
}


def forward(a_g):
    k = np.array([TRUTH["Kx"], TRUTH["Ky"], TRUTH["Kz"]])
    a0 = np.array([TRUTH["A0x"], TRUTH["A0y"], TRUTH["A0z"]])
    e = np.array([[1.0, TRUTH["Exz"], TRUTH["Exy"]],
                  [0.0, 1.0, TRUTH["Eyx"]],
                  [0.0, 0.0, 1.0]])
    return k * (a_g @ e.T + a0)


def simulated_log(seed, poses=24, noise=2e-3, rest_s=3.0, turn_s=1.5):
    """A hand-held log in raw units: rests at well-spread orientations joined by smooth turns."""
    rng = np.random.default_rng(seed)
    # Directions spread over the sphere (a Fibonacci lattice), in random order.
    i = np.arange(poses) + 0.5
    z = 1 - 2 * i / poses
    phi = np.pi * (1 + 5 ** 0.5) * i
    dirs = np.stack([np.sqrt(1 - z * z) * np.cos(phi), np.sqrt(1 - z * z) * np.sin(phi), z], 1)
    dirs = dirs[rng.permutation(poses)]
    n_rest, n_turn = int(rest_s * RATE), int(turn_s * RATE)
    chunks = []
    for p in range(poses):
        chunks.append(np.repeat(dirs[p][None, :], n_rest, 0))
        if p + 1 < poses:
            s = 0.5 - 0.5 * np.cos(np.linspace(0, np.pi, n_turn))[:, None]
            v = (1 - s) * dirs[p] + s * dirs[p + 1]
            chunks.append(v / np.linalg.norm(v, axis=1, keepdims=True))
    a = np.concatenate(chunks)
    raw = forward(a) + rng.normal(0.0, noise, a.shape)
    return raw


def write_csv(path, raw):
    with open(path, "w") as f:
        f.write("ax,ay,az\n")
        for r in raw:
            f.write(",".join(repr(float(v)) for v in r) + "\n")


def test_simulated_log_recovers_truth_within_3_sigma():
    raw = simulated_log(seed=0)
    cal = accelcal.calibrate(raw, rate=RATE, unit="g")
    assert cal.model == "gauge9"
    assert cal.fit["positions"] >= 20
    for name, truth in TRUTH.items():
        value, std = cal.coefficients[name], cal.std[name]
        assert std is not None and std > 0
        assert abs(value - truth) < 3 * std, (name, value, truth, std)


def test_reported_std_is_honest_over_seeds():
    # 10 logs x 9 coefficients: about 95 % of the errors should lie within 2 sigma.
    z = []
    for seed in range(10):
        cal = accelcal.calibrate(simulated_log(seed=100 + seed), rate=RATE, unit="g")
        z += [(cal.coefficients[n] - v) / cal.std[n] for n, v in TRUTH.items()]
    z = np.abs(np.array(z))
    assert np.mean(z < 2) >= 0.85, np.sort(z)[-10:]
    assert z.max() < 4.5


def test_result_equals_the_commands_json_bit_for_bit(tmp_path):
    raw = simulated_log(seed=5)
    log = tmp_path / "log.csv"
    write_csv(log, raw)
    out = tmp_path / "cal.json"
    subprocess.run([accelcal_bin(), "calibrate", str(log), "--rate", "100", "--unit", "g",
                    "--out", str(out)], check=True, capture_output=True)
    cal = accelcal.calibrate(raw, rate=RATE, unit="g")
    assert cal.to_json() == out.read_text()


def test_command_file_loads_and_applies_like_accelcal_apply(tmp_path):
    raw = simulated_log(seed=7)
    log = tmp_path / "log.csv"
    write_csv(log, raw)
    out = tmp_path / "cal.json"
    exe = accelcal_bin()
    subprocess.run([exe, "calibrate", str(log), "--rate", "100", "--unit", "g",
                    "--out", str(out)], check=True, capture_output=True)
    applied = tmp_path / "applied.csv"
    subprocess.run([exe, "apply", str(out), str(log), "--out", str(applied)], check=True,
                   capture_output=True)
    theirs = np.loadtxt(applied, delimiter=",", skiprows=1)
    cal = accelcal.load(out)
    ours = cal.apply(raw)
    assert ours.shape == raw.shape
    # The command writes shortest round-tripping decimals: the numbers are the same.
    np.testing.assert_array_equal(ours, theirs)
    assert accelcal.Calibration.from_json(out.read_text()).to_json() == out.read_text()


def test_calibrated_norm_is_gravity():
    raw = simulated_log(seed=9, noise=1e-4)
    cal = accelcal.calibrate(raw, rate=RATE, unit="g")
    iv = accelcal.detect(raw, rate=RATE)
    means = cal.apply(iv["mean"])
    np.testing.assert_allclose(np.linalg.norm(means, axis=1), G, rtol=2e-4)


class FrameLike:
    """What a pandas DataFrame offers numpy: __array__, nothing else."""

    def __init__(self, data):
        self._data = data

    def __array__(self, dtype=None, copy=None):
        return self._data if dtype is None else self._data.astype(dtype)


def test_array_like_objects_and_lists_are_accepted():
    raw = simulated_log(seed=11)
    direct = accelcal.calibrate(raw, rate=RATE, unit="g")
    framed = accelcal.calibrate(FrameLike(raw), rate=RATE, unit="g")
    listed = accelcal.calibrate(raw.tolist(), rate=RATE, unit="g")
    assert framed.to_json() == direct.to_json() == listed.to_json()
    # Fortran order and int32 cross too (converted, not refused).
    fortran = accelcal.calibrate(np.asfortranarray(raw), rate=RATE, unit="g")
    assert fortran.to_json() == direct.to_json()


def test_detect_returns_the_intervals_as_arrays():
    raw = simulated_log(seed=13, poses=12)
    iv = accelcal.detect(raw, rate=RATE)
    assert len(iv["start"]) == 12
    assert iv["mean"].shape == (12, 3) and iv["se"].shape == (12, 3)
    assert np.all(iv["end"] > iv["start"])
    assert np.all(np.diff(iv["t_start"]) > 0)


def test_positions_mode_and_exports():
    rng = np.random.default_rng(1)
    a = rng.normal(size=(30, 3))
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    means = forward(a) + rng.normal(0, 1e-6, a.shape)
    cal = accelcal.calibrate(means, positions=True, model="gauge9", unit="g")
    for name, truth in TRUTH.items():
        assert abs(cal.coefficients[name] - truth) < 1e-4, name
    assert "T" in cal.export("kalibr") or cal.export("kalibr")
    assert len(cal.export("imutk").strip().splitlines()) == 11


@pytest.mark.parametrize("call, words", [
    (lambda: accelcal.calibrate(np.zeros((10, 2)), rate=RATE), "shape (n, 3)"),
    (lambda: accelcal.calibrate(np.full((10, 3), np.nan), rate=RATE), "acc[0, 0]"),
    (lambda: accelcal.calibrate(simulated_log(1), rate=-5.0), "rate"),
    (lambda: accelcal.calibrate(simulated_log(1, poses=4), rate=RATE), "interval"),
    (lambda: accelcal.calibrate(simulated_log(1), rate=RATE, model="nonsense"), "nonsense"),
    (lambda: accelcal.Calibration.from_json("{}"), "format"),
    (lambda: accelcal.load("/nonexistent/cal.json"), "/nonexistent/cal.json"),
])
def test_bad_input_raises_accelcal_error_naming_the_problem(call, words):
    with pytest.raises(accelcal.Error) as e:
        call()
    assert isinstance(e.value, ValueError)
    assert words in str(e.value), str(e.value)


MPU = REPO / "data" / "mpu9150" / "imu0.log"


def test_gyroscope_with_the_accelerometer_equals_the_command(tmp_path):
    # A real hand-held log: ax ay az (m/s^2) wx wy wz (rad/s) at 100 Hz.
    data = np.loadtxt(MPU)
    out = tmp_path / "imu0.json"
    exe = accelcal_bin()
    subprocess.run([exe, "calibrate", str(MPU), "--rate", "100", "--unit", "m/s^2",
                    "--g", "9.81", "--out", str(out)], check=True, capture_output=True)
    cal = accelcal.calibrate(data[:, :3], gyro=data[:, 3:], rate=100.0, unit="m/s^2", g=9.81)
    assert cal.to_json() == out.read_text()
    gyro = cal.gyroscope
    assert gyro["unit"] == "rad/s"
    rms = gyro["fit"]["rms_direction_error_deg"]
    assert rms["after"] < 0.2 * rms["before"], rms
    applied = tmp_path / "applied.csv"
    subprocess.run([exe, "apply", str(out), str(MPU), "--rate", "100", "--out", str(applied)],
                   check=True, capture_output=True)
    theirs = np.genfromtxt(applied, delimiter=",", names=True)
    acc, rates = accelcal.load(out).apply(data[:, :3], data[:, 3:])
    for i, axis in enumerate("xyz"):
        np.testing.assert_array_equal(acc[:, i], theirs["a" + axis])
        np.testing.assert_array_equal(rates[:, i], theirs["w" + axis])
    with pytest.raises(accelcal.Error, match="no gyroscope"):
        accelcal.calibrate(data[:, :3], rate=100.0, unit="m/s^2", g=9.81).apply(data[:, :3], data[:, 3:])


def test_every_export_target():
    raw = simulated_log(seed=21)
    # The simulated readings are in g (|a| ≈ 1 at rest): a unit of m/s² is refused.
    cal = accelcal.calibrate(raw, rate=RATE, unit="g", g=9.81)
    header = cal.export("c")
    assert "accelcal_apply" in header
    for target in ["imutk", "kalibr", "px4", "ardupilot", "fusion"]:
        assert cal.export(target).strip()
    with pytest.raises(accelcal.Error, match="unknown export target"):
        cal.export("matlab")


def test_noise_equals_the_command_and_finds_the_white_noise(tmp_path):
    # A static sensor: gravity on z, white noise of known density, 5 minutes at 100 Hz.
    rng = np.random.default_rng(4)
    n, rate = 30_000, 100.0
    acc_density, gyro_density = 2e-3, 1e-4          # m/s^2/sqrt(Hz), rad/s/sqrt(Hz)
    acc = np.array([0.1, -0.2, 9.79]) + rng.normal(0, acc_density * rate ** 0.5, (n, 3))
    gyro = np.array([1e-3, -2e-3, 5e-4]) + rng.normal(0, gyro_density * rate ** 0.5, (n, 3))
    path = tmp_path / "still.txt"
    np.savetxt(path, np.hstack([acc, gyro]), fmt="%.17g")
    out = subprocess.run([accelcal_bin(), "noise", str(path), "--rate", "100", "--unit", "m/s^2",
                          "--gyro-unit", "rad/s", "--out", str(tmp_path / "imu.yaml"), "--json"],
                         check=True, capture_output=True, text=True)
    theirs = json.loads(out.stdout)
    ours = accelcal.noise(acc, gyro, rate=rate)
    for sensor in ["accelerometer", "gyroscope"]:
        assert ours[sensor] == theirs[sensor]
    assert ours["kalibr_yaml"].split("\n", 2)[2] == (tmp_path / "imu.yaml").read_text().split("\n", 2)[2]
    for sensor, truth in [("accelerometer", acc_density), ("gyroscope", gyro_density)]:
        for value, std in zip(ours[sensor]["noise_density"], ours[sensor]["std"]["noise_density"]):
            assert abs(value - truth) < 3 * std, (sensor, value, truth, std)
    with pytest.raises(accelcal.Error, match="moves"):
        accelcal.noise(simulated_log(seed=2), rate=RATE, unit="g")


def _imu0_head(tmp_path, name, lines):
    """The first `lines` lines of imu0, their text kept as is (every number reads the same)."""
    path = tmp_path / name
    with open(MPU) as f:
        path.write_text("".join(line for _, line in zip(range(lines), f)))
    return path


def _command(path, columns, out):
    """The command's calibration file (or its error) and its warnings, as the library says them."""
    run = subprocess.run([accelcal_bin(), "calibrate", str(path), "--rate", "100", "--columns",
                          columns, "--unit", "m/s^2", "--g", "9.81", "--out", str(out)],
                         capture_output=True, text=True)
    lines = run.stderr.splitlines()
    warned = [l[len("accelcal: warning: "):] for l in lines if l.startswith("accelcal: warning: ")]
    if run.returncode == 0:
        return out.read_text(), warned
    assert run.returncode == 1, run.stderr
    error = next(l for l in lines if l.startswith("accelcal: error: "))
    return error[len("accelcal: error: "):], warned


@pytest.mark.parametrize("name, lines, columns, kind", [
    ("acc.log", 6000, "ax,ay,az,-,-,-", "scale-bias"),       # accelerometer only, 9 rests
    ("imu0.log", None, "ax,ay,az,wx,wy,wz", "gyroscope"),     # the whole log, with its gyro
    ("short.log", 3000, "ax,ay,az,wx,wy,wz", "refused"),      # 4 rests: refused
])
def test_three_logs_give_the_commands_result_and_warnings(tmp_path, name, lines, columns, kind):
    # The same logs as tests/cli_pipeline.rs: command, library and Python are one pipeline.
    path = MPU if lines is None else _imu0_head(tmp_path, name, lines)
    expected, expected_warnings = _command(path, columns, tmp_path / "cal.json")
    data = np.loadtxt(path)
    gyro = data[:, 3:] if columns.endswith("wz") else None
    # From arrays the messages name the log "<array>" instead of the file.
    rename = lambda text: text.replace(str(path), "<array>")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if kind == "refused":
            with pytest.raises(accelcal.Error) as e:
                accelcal.calibrate(data[:, :3], gyro=gyro, rate=100.0, unit="m/s^2", g=9.81)
            assert str(e.value).splitlines()[0] == rename(expected)
            assert "too few distinct orientations" in expected
        else:
            cal = accelcal.calibrate(data[:, :3], gyro=gyro, rate=100.0, unit="m/s^2", g=9.81)
            assert cal.to_json() == expected
            assert (cal.gyroscope is not None) == (kind == "gyroscope")
    got = [str(w.message).splitlines()[0] for w in caught]
    assert all(issubclass(w.category, UserWarning) for w in caught)
    assert got == [rename(w) for w in expected_warnings]
    if kind == "scale-bias":
        assert any("scale-bias" in w for w in got), got
