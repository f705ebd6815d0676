"""Type stubs of accelcal's native module: signatures, units and what each call returns."""

from os import PathLike
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
"""An (n, 3) array-like: a numpy array, a list of rows, or any object with __array__ (a pandas DataFrame)."""

class Error(ValueError):
    """Bad input, or data that cannot support the result asked for; the message says which."""

class Calibration:
    """A calibration: coefficients, their 1-sigma, and how the fit went (the calibration file)."""

    @property
    def coefficients(self) -> Dict[str, float]:
        """The 15 coefficients by name: K (raw units per g), A0 (g), E (rad), K2 (raw units per g^2)."""
    @property
    def std(self) -> Dict[str, Optional[float]]:
        """1-sigma of each coefficient, in its unit; None where the model fixes it."""
    @property
    def model(self) -> str:
        """The model fitted: gauge12, gauge9, scale-bias, paper15 or linear12."""
    @property
    def unit(self) -> str:
        """The raw unit of the accelerometer readings (pulse, count, m/s^2, g, ...)."""
    @property
    def g(self) -> float:
        """Local gravity in m/s^2 that one g stands for."""
    @property
    def fit(self) -> Dict[str, Any]:
        """How the fit went: method, positions, sigma (g^2), residual_rms_g (g), evaluations, ..."""
    @property
    def gyroscope(self) -> Optional[Dict[str, Any]]:
        """The gyroscope part, as the file's `gyroscope` object: unit, scale (raw units per rad/s),
        bias (raw units), misalignment (3x3 rows, unit diagonal), std, fit; None without one."""
    @property
    def magnetometer(self) -> Optional[Dict[str, Any]]:
        """The magnetometer part, as the file's `magnetometer` object: unit, field_strength_ut,
        matrix M and offset b (raw = M m + b), correction (M^-1), std, fit; None without one."""
    @property
    def not_identifiable(self) -> List[str]:
        """Names of the coefficients whose 1-sigma exceeds their value."""
    def apply(
        self,
        raw_acc: ArrayLike,
        raw_gyro: Optional[ArrayLike] = None,
        raw_mag: Optional[ArrayLike] = None,
    ) -> Union[np.ndarray, Tuple[np.ndarray, ...]]:
        """Calibrated specific force in m/s^2, shape (n, 3), of raw accelerometer readings (n, 3);
        with raw_gyro (n, 3) also the angular rates in rad/s, with raw_mag (n, 3) the magnetic
        field in the accelerometer's frame (uT with a field strength, else unit length): the
        tuple (acc, gyro, mag) of those given, in that order."""
    def to_json(self) -> str:
        """The calibration file's text, exactly as `accelcal calibrate` writes it."""
    @staticmethod
    def from_json(text: str) -> "Calibration":
        """A calibration from the text of a calibration file."""
    def export(
        self,
        target: str,
        *,
        device_id: Optional[int] = None,
        mag_device_id: Optional[int] = None,
        instance: int = 0,
        sysid: int = 1,
        force: bool = False,
        gyro_file: bool = False,
    ) -> str:
        """The text `accelcal export --to TARGET` writes: "imutk", "kalibr", "c" (C99 header),
        "px4", "ardupilot" or "fusion", with the calibration's gyroscope and magnetometer.
        What the target cannot hold, and the error that leaves, is given to `warnings`.
        device_id, mag_device_id (CAL_ACCn_ID / CAL_MAGn_ID), instance (0-3) and sysid are
        PX4's; force writes values outside a target's ranges; gyro_file=True returns imu_tk's
        separate gyroscope file."""

def load(path: Union[str, PathLike]) -> Calibration:
    """Reads a calibration file written by the `accelcal` command."""

def calibrate(
    acc: ArrayLike,
    *,
    gyro: Optional[ArrayLike] = None,
    mag: Optional[ArrayLike] = None,
    t: Optional[ArrayLike] = None,
    rate: Optional[float] = None,
    unit: str = "pulse",
    g: float | None = None,
    gyro_unit: str = "auto",
    mag_unit: str = "count",
    field_strength: Optional[float] = None,
    model: str = "auto",
    method: str = "lm",
    positions: bool = False,
) -> Calibration:
    """Calibrates from a raw log (acc (n, 3) raw readings; t in s or rate in Hz; gyro (n, 3) raw
    rates in gyro_unit calibrates the gyroscope too, mag (n, 3) raw magnetometer readings in
    mag_unit the magnetometer, in uT when field_strength (uT) is given) or, with positions=True, from position
    means (one row per static pose; mag, if given, the magnetometer's mean at each pose: static
    shots, at least 12). method: lm, turntable, nafsa, oafsa, safsa, nafsa-joint.
    The same pipeline as `accelcal calibrate`; its warnings are issued as UserWarning."""

def detect(
    acc: ArrayLike,
    gyro: Optional[ArrayLike] = None,
    mag: Optional[ArrayLike] = None,
    t: Optional[ArrayLike] = None,
    rate: Optional[float] = None,
) -> Dict[str, np.ndarray]:
    """The static intervals a calibration of this log uses: start, end (sample indices, end
    exclusive), t_start, t_end (s), mean (m, 3) raw reading and se (m, 3) its standard error."""

def noise(
    acc: ArrayLike,
    gyro: Optional[ArrayLike] = None,
    mag: Optional[ArrayLike] = None,
    t: Optional[ArrayLike] = None,
    rate: Optional[float] = None,
    *,
    unit: str = "m/s^2",
    gyro_unit: str = "rad/s",
    calibration: Optional[Calibration] = None,
) -> Dict[str, Any]:
    """The noise of a static log (acc in unit, or raw with calibration; gyro in gyro_unit):
    per sensor ("accelerometer", "gyroscope") the per-axis noise_density (m/s^2/sqrt(Hz),
    rad/s/sqrt(Hz)), random_walk, bias_instability with their std, and the Allan curves
    (tau_s, adev, 1-sigma band); plus "kalibr_yaml" (Kalibr's imu.yaml text) and "warnings".
    A log that moves is refused with accelcal.Error."""

def read_log(
    path: Union[str, PathLike],
    *,
    topic: Optional[List[str]] = None,
    instance: Optional[int] = None,
    imu_type: Optional[str] = None,
) -> Dict[str, Any]:
    """A log file as the command reads it, a recorder's (ROS bag, MCAP, db3, PX4 ULog, NovAtel
    ASCII) told by its first bytes: "t" (s), "acc" and "gyro" ((n, 3); a recorder's in m/s^2
    and rad/s), "said", "device_ids" ({"accel", "gyro", "mag"}), "columns" (mx, my, mz, temp:
    {"unit", "from", "values"}) and "notes"."""
