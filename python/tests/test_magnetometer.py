"""The magnetometer from Python (issue 24): `calibrate(acc, mag=…)` on a simulated 9-DoF
hand-held log, written here with numpy from the model raw = M·m + b (m the field in the
accelerometer's frame), independently of the Rust code; the result against the simulated
truth and against `accelcal calibrate` on the same log, bit for bit; `apply(…, raw_mag=…)`.
"""

import subprocess

import numpy as np
import pytest

import accelcal
from commands import accelcal_bin

RATE = 100.0
FIELD_UT = 50.0
DIP_DEG = 62.0
# The accelerometer in g, already in the fit's gauge (so its frame is the true one).
K, A0 = np.array([1.004, 0.996, 1.011]), np.array([0.012, -0.008, 0.02])
# The magnetometer in µT: a soft iron near 1 (not symmetric), turned from the accelerometer,
# and tens of µT of hard iron.
SOFT = np.array([[1.05, 0.03, -0.02], [0.01, 0.94, 0.04], [-0.02, 0.05, 1.01]])
HARD = np.array([18.0, -35.0, 9.0])


def rotation(axis, angle):
    """The rotation matrix of `angle` (rad) about `axis` (Rodrigues)."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * kx + (1 - np.cos(angle)) * kx @ kx


M_TRUE = SOFT @ rotation([1.0, -2.0, 0.5], np.radians(20.0))


def quaternion_matrix(q):
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def simulated_9dof(seed, rests=40, acc_noise=2e-3, mag_noise=0.05):
    """Raw (acc in g, mag in µT) of a hand-held session: rests of 2 s at random attitudes
    joined by 1.5 s turns (quaternions interpolated), at 100 Hz."""
    rng = np.random.default_rng(seed)
    up = np.array([0.0, 0.0, 1.0])
    dip = np.radians(DIP_DEG)
    field_world = FIELD_UT * np.array([np.cos(dip), 0.0, -np.sin(dip)])
    quats = rng.normal(size=(rests, 4))
    quats /= np.linalg.norm(quats, axis=1, keepdims=True)
    n_rest, n_turn = int(2.0 * RATE), int(1.5 * RATE)
    attitudes = []
    for p in range(rests):
        attitudes += [quats[p]] * n_rest
        if p + 1 < rests:
            q0, q1 = quats[p], quats[p + 1] * np.sign(quats[p] @ quats[p + 1])
            for s in 0.5 - 0.5 * np.cos(np.linspace(0, np.pi, n_turn)):
                attitudes.append((1 - s) * q0 + s * q1)
    # The body-to-world rotation R: what the body reads is Rᵀ·(world vector).
    rs = np.array([quaternion_matrix(q) for q in attitudes])
    a = np.einsum("nji,j->ni", rs, up)
    m = np.einsum("nji,j->ni", rs, field_world)
    acc = K * (a + A0) + rng.normal(0.0, acc_noise, a.shape)
    mag = m @ M_TRUE.T + HARD + rng.normal(0.0, mag_noise, m.shape)
    return acc, mag, m


def write_log(path, acc, mag):
    with open(path, "w") as f:
        f.write("ax,ay,az,mx,my,mz\n")
        for r in np.hstack([acc, mag]):
            f.write(",".join(repr(float(v)) for v in r) + "\n")


def assert_the_truth_within_4_sigma(got):
    """M per µT of field against the truth's M_TRUE (raw µT per field µT), b against HARD and
    the dip, each within 4 of its reported 1σ."""
    matrix, offset = np.array(got["matrix"]), np.array(got["offset"])
    std_m, std_b = np.array(got["std"]["matrix"]), np.array(got["std"]["offset"])
    assert np.all(std_m > 0) and np.all(std_b > 0)
    assert np.all(np.abs(matrix - M_TRUE) < 4 * std_m), (matrix - M_TRUE) / std_m
    assert np.all(np.abs(offset - HARD) < 4 * std_b), (offset - HARD) / std_b
    assert abs(got["fit"]["dip_deg"] - DIP_DEG) < 4 * got["fit"]["dip_sd_deg"] + 1e-9


def test_magnetometer_recovers_the_simulated_iron_and_matches_the_command(tmp_path):
    acc, mag, m_true = simulated_9dof(seed=3)
    cal = accelcal.calibrate(acc, mag=mag, rate=RATE, unit="g", mag_unit="uT",
                             field_strength=FIELD_UT)
    got = cal.magnetometer
    assert got["unit"] == "uT" and got["field_strength_ut"] == FIELD_UT
    assert_the_truth_within_4_sigma(got)
    # apply: the field in the accelerometer's frame, 50 µT in every orientation.
    a, field = cal.apply(acc, raw_mag=mag)
    assert a.shape == field.shape == mag.shape
    err = np.linalg.norm(field - m_true, axis=1)
    assert np.median(err) < 0.2, np.median(err)
    # The command on the same log writes the same file, bit for bit.
    log, out = tmp_path / "log.csv", tmp_path / "cal.json"
    write_log(log, acc, mag)
    o = subprocess.run([accelcal_bin(), "calibrate", str(log), "--rate", "100", "--unit", "g",
                        "--mag-unit", "uT", "--field-strength", str(FIELD_UT),
                        "--out", str(out)], capture_output=True, text=True)
    assert o.returncode == 0, o.stderr
    assert cal.to_json() == out.read_text()
    loaded = accelcal.load(out)
    np.testing.assert_array_equal(loaded.apply(acc, raw_mag=mag)[1], field)


@pytest.mark.parametrize("call, words", [
    (lambda acc, mag: accelcal.calibrate(acc, mag=mag[:-1], rate=RATE, unit="g"),
     "mag has"),
    (lambda acc, mag: accelcal.calibrate(acc, mag=mag, rate=RATE, unit="g",
                                         field_strength=-1.0), "field_strength"),
    (lambda acc, mag: accelcal.calibrate(acc[:30], gyro=mag[:30], positions=True, unit="g"),
     "no gyro, t or rate"),
    (lambda acc, mag: accelcal.calibrate(acc[:30], mag=mag[:29], positions=True, unit="g"),
     "one magnetometer mean per position"),
    (lambda acc, mag: accelcal.calibrate(acc, rate=RATE, unit="g").apply(acc, raw_mag=mag),
     "no magnetometer"),
])
def test_magnetometer_misuse_raises_naming_it(call, words):
    acc, mag, _ = simulated_9dof(seed=4, rests=30)
    with pytest.raises(accelcal.Error, match=words):
        call(acc, mag)


def simulated_shots(seed, shots=24, acc_noise=5e-5, mag_noise=0.025):
    """Static shots: the means of both sensors at `shots` random attitudes (acc in g, mag in
    µT), with white noise on each mean."""
    rng = np.random.default_rng(seed)
    dip = np.radians(DIP_DEG)
    field_world = FIELD_UT * np.array([np.cos(dip), 0.0, -np.sin(dip)])
    quats = rng.normal(size=(shots, 4))
    rs = np.array([quaternion_matrix(q) for q in quats])
    a = np.einsum("nji,j->ni", rs, [0.0, 0.0, 1.0])
    m = np.einsum("nji,j->ni", rs, field_world)
    acc = K * (a + A0) + rng.normal(0.0, acc_noise, a.shape)
    mag = m @ M_TRUE.T + HARD + rng.normal(0.0, mag_noise, m.shape)
    return acc, mag


def test_static_shots_calibrate_both_sensors_as_the_command_does(tmp_path):
    """positions=True with mag: the magnetometer from static shots (issue 29), against the
    simulated iron and against `accelcal calibrate` of the same positions file."""
    acc, mag = simulated_shots(seed=29)
    cal = accelcal.calibrate(acc, mag=mag, positions=True, unit="g", mag_unit="uT",
                             field_strength=FIELD_UT)
    assert_the_truth_within_4_sigma(cal.magnetometer)
    shots, out = tmp_path / "shots.csv", tmp_path / "cal.json"
    write_log(shots, acc, mag)
    o = subprocess.run([accelcal_bin(), "calibrate", str(shots), "--unit", "g",
                        "--mag-unit", "uT", "--field-strength", str(FIELD_UT),
                        "--out", str(out)], capture_output=True, text=True)
    assert o.returncode == 0, o.stderr
    assert cal.to_json() == out.read_text()
