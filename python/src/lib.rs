//! Python bindings of accelcal: numpy arrays in, the library's types through, numpy arrays and
//! dicts out. Every computation is the Rust library's; this layer only converts and releases
//! the GIL around the work.

use accelcal::coefficients::NAMES;
use accelcal::detect::Interval;
use accelcal::gravity::GravitySource;
use accelcal::gyro::GyroCalibration;
use accelcal::io::MagShots;
use accelcal::io::calibration_file::{
    gyro_to_json, parse_calibration, parse_gyroscope, read_calibration, read_gyroscope, to_json,
    to_json_all,
};
use accelcal::io::calibration_mag::{mag_to_json, parse_magnetometer, read_magnetometer};
use accelcal::io::export;
use accelcal::io::log::Log;
use accelcal::mag::MagCalibration;
use accelcal::model::Inverse;
use accelcal::pipeline::{
    GyroSettings, MagSettings, Message, Method, ModelChoice, Options, Source,
};
use accelcal::strategy::direct::{G_LOCAL, Units};
use accelcal::{Calibration, Position, Positions};
use nalgebra::Vector3;
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

create_exception!(
    accelcal,
    Error,
    PyValueError,
    "Bad input, or data that cannot support the result asked for; the message says which."
);

fn error(message: impl std::fmt::Display) -> PyErr {
    Error::new_err(message.to_string())
}

/// An `(n, 3)` array-like as the library's vectors; every value must be finite.
fn vectors(name: &str, a: &PyArrayLike2<'_, f64, AllowTypeChange>) -> PyResult<Vec<Vector3<f64>>> {
    let v = a.as_array();
    if v.ncols() != 3 {
        return Err(error(format!(
            "{name}: expected an array of shape (n, 3), got ({}, {})",
            v.nrows(),
            v.ncols()
        )));
    }
    let mut out = Vec::with_capacity(v.nrows());
    for (row, r) in v.rows().into_iter().enumerate() {
        if let Some(col) = (0..3).find(|&c| !r[c].is_finite()) {
            return Err(error(format!(
                "{name}[{row}, {col}]: {} is not a finite number",
                r[col]
            )));
        }
        out.push(Vector3::new(r[0], r[1], r[2]));
    }
    Ok(out)
}

/// Vectors as an `(n, 3)` numpy array (the buffer moves to numpy, no copy).
fn to_array<'py>(py: Python<'py>, v: &[Vector3<f64>]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = v.iter().flat_map(|x| [x.x, x.y, x.z]).collect();
    Array2::from_shape_vec((v.len(), 3), flat)
        .expect("n × 3 values")
        .into_pyarray(py)
}

/// Gives each of `texts` to Python's `warnings` module (as a UserWarning).
fn warn_texts<'a>(py: Python<'_>, texts: impl IntoIterator<Item = &'a str>) -> PyResult<()> {
    let warnings = py.import("warnings")?;
    let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
    for text in texts {
        warnings.call_method1("warn", (text, &category, 2))?;
    }
    Ok(())
}

/// Gives each warning of a calibration to Python's `warnings` module (as a UserWarning).
fn warn_all(py: Python<'_>, messages: &[Message]) -> PyResult<()> {
    warn_texts(
        py,
        messages.iter().filter_map(|m| match m {
            Message::Warning(text) => Some(text.as_str()),
            _ => None,
        }),
    )
}

/// `value` as an integer in `lo..=hi`, or an error naming the argument `name`, as the
/// command's range checks of its options do.
fn in_range<T: TryFrom<i64>>(name: &str, value: i64, lo: i64, hi: i64) -> PyResult<T> {
    if (lo..=hi).contains(&value)
        && let Ok(v) = T::try_from(value)
    {
        return Ok(v);
    }
    Err(error(format!("{name} must be {lo} to {hi}, not {value}")))
}

/// Runs the library's calibration pipeline without the GIL; its warnings go to `warnings`,
/// also when it fails.
fn run_pipeline(py: Python<'_>, options: &Options) -> PyResult<accelcal::pipeline::Outcome> {
    match py.detach(|| accelcal::pipeline::calibrate(options)) {
        Ok(outcome) => {
            warn_all(py, &outcome.messages)?;
            Ok(outcome)
        }
        Err(failure) => {
            warn_all(py, &failure.messages)?;
            Err(error(failure.error))
        }
    }
}

/// A JSON value as the Python object `json.loads` would give.
fn to_python<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    let json = py.import("json")?;
    json.call_method1("loads", (v.to_string(),))
}

/// The log the library reads from a file, built from arrays.
fn log_of(
    acc: Vec<Vector3<f64>>,
    gyro: Option<Vec<Vector3<f64>>>,
    mag: Option<Vec<Vector3<f64>>>,
    t: Option<Vec<f64>>,
    rate: Option<f64>,
) -> PyResult<Log> {
    for (name, rows) in [("gyro", &gyro), ("mag", &mag)] {
        if let Some(r) = rows
            && r.len() != acc.len()
        {
            return Err(error(format!(
                "{name} has {} rows but acc has {}",
                r.len(),
                acc.len()
            )));
        }
    }
    let (t, timed) = match (t, rate) {
        (Some(_), Some(_)) => return Err(error("give either t or rate, not both")),
        (Some(t), None) => {
            if t.len() != acc.len() {
                return Err(error(format!(
                    "t has {} values but acc has {} rows",
                    t.len(),
                    acc.len()
                )));
            }
            if let Some(j) = (1..t.len()).find(|&j| !(t[j] > t[j - 1])) {
                return Err(error(format!(
                    "t[{j}] = {} does not increase (t[{}] = {})",
                    t[j],
                    j - 1,
                    t[j - 1]
                )));
            }
            (Some(t), true)
        }
        (None, Some(rate)) => {
            if !(rate > 0.0 && rate.is_finite()) {
                return Err(error(format!(
                    "rate must be a positive number of Hz, not {rate}"
                )));
            }
            (
                Some((0..acc.len()).map(|j| j as f64 / rate).collect()),
                false,
            )
        }
        (None, None) => (None, false),
    };
    let lines = (1..=acc.len()).collect();
    Ok(Log {
        file: "<array>".into(),
        t,
        timed,
        accel: acc,
        gyro,
        mag,
        lines,
        notes: Vec::new(),
    })
}

/// A calibration: the coefficients, their 1σ, and how the fit went.
#[pyclass(module = "accelcal", name = "Calibration", frozen)]
struct PyCalibration {
    inner: Calibration,
    gyro: Option<GyroCalibration>,
    /// The magnetometer's part, when the calibration has one.
    mag: Option<MagCalibration>,
    /// The file's `g_source` (where g came from), kept so that `to_json` writes the file the
    /// command writes.
    g_source: Option<serde_json::Value>,
    /// The file's `provenance` (the recorder's device ids, the temperature at the rests),
    /// kept for the same reason.
    provenance: Option<serde_json::Value>,
}

#[pymethods]
impl PyCalibration {
    /// The 15 coefficients by name (K in raw units per g, A0 in g, E in rad, K2 in raw units per g²).
    #[getter]
    fn coefficients<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, name) in NAMES.iter().enumerate() {
            d.set_item(*name, self.inner.coefficients.0[k])?;
        }
        Ok(d)
    }

    /// 1σ of each coefficient by name; None where the model fixes it.
    #[getter]
    fn std<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, name) in NAMES.iter().enumerate() {
            d.set_item(*name, self.inner.std[k].filter(|v| v.is_finite()))?;
        }
        Ok(d)
    }

    /// The model's name (gauge12, gauge9, paper15, linear12, …).
    #[getter]
    fn model(&self) -> String {
        self.inner.model.name().to_string()
    }

    /// The raw unit of the accelerometer readings.
    #[getter]
    fn unit(&self) -> String {
        self.inner.output_unit.clone()
    }

    /// Local gravity (m/s²) that one g stands for.
    #[getter]
    fn g(&self) -> f64 {
        self.inner.g_local
    }

    /// How the fit went, as in the calibration file's `fit` object.
    #[getter]
    fn fit<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &to_json(&self.inner)["fit"])
    }

    /// The gyroscope's calibration as in the file's `gyroscope` object (unit, scale in raw
    /// units per rad/s, bias in raw units, misalignment rows, std, fit), or None.
    #[getter]
    fn gyroscope<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.gyro
            .as_ref()
            .map(|g| to_python(py, &gyro_to_json(g)))
            .transpose()
    }

    /// The magnetometer's calibration as in the file's `magnetometer` object (unit, field
    /// strength, matrix M and offset b of raw = M·m + b, correction M⁻¹, std, fit), or None.
    #[getter]
    fn magnetometer<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.mag
            .as_ref()
            .map(|m| to_python(py, &mag_to_json(m)))
            .transpose()
    }

    /// Names of the coefficients whose 1σ exceeds their value.
    #[getter]
    fn not_identifiable(&self) -> Vec<&'static str> {
        self.inner.not_identifiable_names()
    }

    /// Calibrated specific force (m/s², an `(n, 3)` array) of raw accelerometer readings;
    /// with `raw_gyro` and/or `raw_mag`, the tuple of the specific force, the angular rate
    /// (rad/s) and the magnetic field (the accelerometer's frame, µT or unit length), in that
    /// order, of those given.
    #[pyo3(signature = (raw_acc, raw_gyro=None, raw_mag=None))]
    fn apply<'py>(
        &self,
        py: Python<'py>,
        raw_acc: PyArrayLike2<'py, f64, AllowTypeChange>,
        raw_gyro: Option<PyArrayLike2<'py, f64, AllowTypeChange>>,
        raw_mag: Option<PyArrayLike2<'py, f64, AllowTypeChange>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mag = match (&raw_mag, &self.mag) {
            (None, _) => None,
            (Some(_), None) => {
                return Err(error(
                    "this calibration has no magnetometer part: do not pass raw_mag",
                ));
            }
            (Some(m), Some(c)) => Some((vectors("raw_mag", m)?, c)),
        };
        let gyro = match (&raw_gyro, &self.gyro) {
            (None, _) => None,
            (Some(_), None) => {
                return Err(error(
                    "this calibration has no gyroscope part: pass raw_acc only",
                ));
            }
            (Some(w), Some(g)) => Some((vectors("raw_gyro", w)?, g)),
        };
        let raw = vectors("raw_acc", &raw_acc)?;
        let cal = &self.inner;
        let out = py.detach(|| -> Result<Vec<Vector3<f64>>, String> {
            let inv = Inverse::new(&cal.coefficients).map_err(|e| e.to_string())?;
            raw.iter()
                .enumerate()
                .map(|(j, n)| {
                    inv.apply(n)
                        .map(|a| a * cal.g_local)
                        .map_err(|e| format!("raw_acc[{j}]: {e}"))
                })
                .collect()
        });
        let acc = to_array(py, &out.map_err(error)?).into_any();
        if gyro.is_none() && mag.is_none() {
            return Ok(acc);
        }
        let mut parts = vec![acc];
        if let Some((w, g)) = gyro {
            let rates = py
                .detach(|| g.model.calibrate(&w))
                .ok_or_else(|| error("the gyroscope's calibration is singular"))?;
            parts.push(to_array(py, &rates).into_any());
        }
        if let Some((m, c)) = mag {
            let field = py
                .detach(|| c.calibrate(&m))
                .ok_or_else(|| error("the magnetometer's calibration is singular"))?;
            parts.push(to_array(py, &field).into_any());
        }
        Ok(pyo3::types::PyTuple::new(py, parts)?.into_any())
    }

    /// The calibration file's text, exactly as `accelcal calibrate` writes it.
    fn to_json(&self) -> PyResult<String> {
        let mut v = to_json_all(&self.inner, self.gyro.as_ref(), self.mag.as_ref());
        if let Some(source) = &self.g_source {
            v["g_source"] = source.clone();
        }
        if let Some(p) = &self.provenance {
            v["provenance"] = p.clone();
        }
        Ok(serde_json::to_string_pretty(&v).map_err(error)? + "\n")
    }

    /// A calibration from the text of a calibration file.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<PyCalibration> {
        let inner = parse_calibration("<text>", text).map_err(error)?;
        let v: serde_json::Value = serde_json::from_str(text).map_err(error)?;
        let gyro = parse_gyroscope("<text>", &v).map_err(error)?;
        let mag = parse_magnetometer("<text>", &v).map_err(error)?;
        let g_source = v.get("g_source").cloned();
        let provenance = v.get("provenance").cloned();
        Ok(PyCalibration {
            inner,
            gyro,
            mag,
            g_source,
            provenance,
        })
    }

    /// The export for `target` ("imutk", "kalibr", "c", "px4", "ardupilot" or "fusion") of
    /// the calibration with its gyroscope and magnetometer, as `accelcal export` writes it;
    /// what the target cannot hold, and the error that leaves, goes to `warnings`. The PX4
    /// options are the command's (`--device-id`, `--mag-device-id`, `--instance`,
    /// `--sysid`); `force` writes values outside a target's ranges with a warning;
    /// `gyro_file=True` returns imu_tk's separate gyroscope file instead.
    #[pyo3(signature = (target, *, device_id=None, mag_device_id=None, instance=0, sysid=1, force=false, gyro_file=false))]
    #[allow(clippy::too_many_arguments)]
    fn export(
        &self,
        py: Python<'_>,
        target: &str,
        device_id: Option<i64>,
        mag_device_id: Option<i64>,
        instance: i64,
        sysid: i64,
        force: bool,
        gyro_file: bool,
    ) -> PyResult<String> {
        let id = |name: &str, v: Option<i64>| {
            v.map(|v| in_range::<u32>(name, v, 1, i32::MAX as i64))
                .transpose()
        };
        // As the command: PX4's ids from the file's provenance when device_id is not given.
        let logged = match (&self.provenance, target) {
            (Some(p), "px4") => accelcal::provenance::Provenance::from_json(
                "<calibration>",
                &serde_json::json!({ "provenance": p }),
            )
            .map_err(error)?
            .map(|p| p.device_ids)
            .unwrap_or_default(),
            _ => Default::default(),
        };
        let options = export::Options {
            device_id: id("device_id", device_id)?,
            logged,
            mag_device_id: id("mag_device_id", mag_device_id)?,
            instance: in_range("instance", instance, 0, 3)?,
            sysid: in_range("sysid", sysid, 1, 255)?,
            force,
        };
        let e = export::export(
            target,
            &self.inner,
            self.gyro.as_ref(),
            self.mag.as_ref(),
            &options,
        )
        .map_err(error)?;
        let mut warnings = e.warnings;
        let text = match (gyro_file, e.gyro_text) {
            (true, Some(g)) => g,
            (true, None) => {
                return Err(error(format!(
                    "gyro_file=True: --to {target} writes no separate gyroscope file (only \
                     imutk does, for a calibration with a gyroscope)"
                )));
            }
            (false, gyro_text) => {
                if gyro_text.is_some() {
                    warnings.push(
                        "the calibration has a gyroscope: export it for imu_tk with \
                         gyro_file=True"
                            .into(),
                    );
                }
                e.text
            }
        };
        warn_texts(py, warnings.iter().map(String::as_str))?;
        Ok(text)
    }

    fn __repr__(&self) -> String {
        format!(
            "<accelcal.Calibration model={} method={} positions={} residual_rms_g={:.3e}>",
            self.inner.model.name(),
            self.inner.fit.method,
            self.inner.fit.positions,
            self.inner.fit.residual_rms_g
        )
    }
}

/// Reads a calibration file written by the `accelcal` command.
#[pyfunction]
fn load(path: std::path::PathBuf) -> PyResult<PyCalibration> {
    let inner = read_calibration(&path).map_err(error)?;
    let gyro = read_gyroscope(&path).map_err(error)?;
    let mag = read_magnetometer(&path).map_err(error)?;
    // The file was read and checked just above; its `g_source` and `provenance` are kept as
    // they are.
    let v = std::fs::read_to_string(&path)
        .ok()
        .and_then(|text| serde_json::from_str::<serde_json::Value>(&text).ok());
    let kept = |key: &str| v.as_ref().and_then(|v| v.get(key).cloned());
    Ok(PyCalibration {
        inner,
        gyro,
        mag,
        g_source: kept("g_source"),
        provenance: kept("provenance"),
    })
}

/// Calibrates from a raw log (default) or from position means (`positions=True`; with `mag`,
/// the magnetometer's means at the same positions: static shots).
#[pyfunction]
#[pyo3(signature = (acc, *, gyro=None, mag=None, t=None, rate=None, unit="pulse", g=None, gyro_unit="auto", mag_unit="count", field_strength=None, model="auto", method="lm", positions=false))]
#[allow(clippy::too_many_arguments)]
fn calibrate<'py>(
    py: Python<'py>,
    acc: PyArrayLike2<'py, f64, AllowTypeChange>,
    gyro: Option<PyArrayLike2<'py, f64, AllowTypeChange>>,
    mag: Option<PyArrayLike2<'py, f64, AllowTypeChange>>,
    t: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
    rate: Option<f64>,
    unit: &str,
    g: Option<f64>,
    gyro_unit: &str,
    mag_unit: &str,
    field_strength: Option<f64>,
    model: &str,
    method: &str,
    positions: bool,
) -> PyResult<PyCalibration> {
    accelcal::validate::check_unit(mag_unit).map_err(|e| error(format!("mag_unit {e}")))?;
    if let Some(f) = field_strength
        && !(f.is_finite() && f > 0.0)
    {
        return Err(error(format!(
            "field_strength must be a positive number of µT, not {f}"
        )));
    }
    let model: ModelChoice = model.parse().map_err(error)?;
    let method: Method = method.parse().map_err(error)?;
    let acc = vectors("acc", &acc)?;
    let source = if positions {
        if gyro.is_some() || t.is_some() || rate.is_some() {
            return Err(error(
                "positions=True takes position means only (and the magnetometer's beside \
                 them): no gyro, t or rate",
            ));
        }
        let n = acc.len();
        let positions = Positions {
            items: acc
                .into_iter()
                .map(|n| Position {
                    n,
                    se: None,
                    known: None,
                })
                .collect(),
        };
        // Static shots: the magnetometer's mean at each pose, as a positions file's mx, my, mz.
        match mag.as_ref().map(|m| vectors("mag", m)).transpose()? {
            Some(means) if means.len() != n => {
                return Err(error(format!(
                    "mag has {} rows, acc {n}: one magnetometer mean per position",
                    means.len()
                )));
            }
            Some(means) => Source::Shots(
                positions,
                MagShots {
                    means,
                    se: None,
                    lines: (1..=n).collect(),
                },
            ),
            None => Source::Positions(positions),
        }
    } else {
        let gyro = gyro.as_ref().map(|g| vectors("gyro", g)).transpose()?;
        let mag = mag.as_ref().map(|m| vectors("mag", m)).transpose()?;
        let t = t.map(|t| t.as_array().to_vec());
        Source::Log(log_of(acc, gyro, mag, t, rate)?)
    };
    // Recorded in the file as the command records it: given, or the default.
    let (g, g_source) = match g {
        Some(g) => (g, GravitySource::Given),
        None => (G_LOCAL, GravitySource::Default),
    };
    let options = Options {
        units: Units {
            output_unit: unit.to_string(),
            g_local: g,
        },
        g_source: Some(g_source),
        model,
        method: Some(method),
        gyro: GyroSettings {
            unit: gyro_unit.to_string(),
            ..GyroSettings::default()
        },
        mag: MagSettings {
            unit: mag_unit.to_string(),
            field_strength_ut: field_strength,
            ..MagSettings::default()
        },
        ..Options::new(source)
    };
    let outcome = run_pipeline(py, &options)?;
    Ok(PyCalibration {
        inner: outcome.calibration,
        gyro: outcome.gyroscope.map(|g| g.calibration),
        mag: outcome.magnetometer,
        g_source: outcome.g_source.map(|s| s.to_json()),
        provenance: outcome.provenance.map(|p| p.to_json()),
    })
}

fn intervals_dict<'py>(py: Python<'py>, iv: &[Interval]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let col = |f: &dyn Fn(&Interval) -> f64| -> Bound<'py, PyArray1<f64>> {
        iv.iter().map(f).collect::<Vec<_>>().into_pyarray(py)
    };
    d.set_item(
        "start",
        iv.iter()
            .map(|i| i.start as u64)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item(
        "end",
        iv.iter()
            .map(|i| i.end as u64)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item("t_start", col(&|i| i.t_start))?;
    d.set_item("t_end", col(&|i| i.t_end))?;
    d.set_item(
        "mean",
        to_array(py, &iv.iter().map(|i| i.mean).collect::<Vec<_>>()),
    )?;
    d.set_item(
        "se",
        to_array(py, &iv.iter().map(|i| i.se).collect::<Vec<_>>()),
    )?;
    Ok(d)
}

/// The static intervals of a raw log that a calibration uses: sample ranges `start..end`,
/// times (s), mean raw reading and its standard error per axis.
#[pyfunction]
#[pyo3(signature = (acc, gyro=None, t=None, rate=None))]
fn detect<'py>(
    py: Python<'py>,
    acc: PyArrayLike2<'py, f64, AllowTypeChange>,
    gyro: Option<PyArrayLike2<'py, f64, AllowTypeChange>>,
    t: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
    rate: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let acc = vectors("acc", &acc)?;
    let gyro = gyro.as_ref().map(|g| vectors("gyro", g)).transpose()?;
    let log = log_of(acc, gyro, None, t.map(|t| t.as_array().to_vec()), rate)?;
    let outcome = run_pipeline(py, &Options::new(Source::Log(log)))?;
    match &outcome.detection {
        Some(d) => intervals_dict(py, &d.intervals),
        None => Err(error("a log's calibration found no intervals")),
    }
}

/// The noise of a static log: overlapping Allan deviation of every axis and the white noise
/// density N, bias instability B and random walk K per axis with their 1σ, as a dict (the
/// JSON of `accelcal noise --json`) plus "kalibr_yaml" and "warnings".
#[pyfunction]
#[pyo3(signature = (acc, gyro=None, t=None, rate=None, *, unit="m/s^2", gyro_unit="rad/s", calibration=None))]
#[allow(clippy::too_many_arguments)]
fn noise<'py>(
    py: Python<'py>,
    acc: PyArrayLike2<'py, f64, AllowTypeChange>,
    gyro: Option<PyArrayLike2<'py, f64, AllowTypeChange>>,
    t: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
    rate: Option<f64>,
    unit: &str,
    gyro_unit: &str,
    calibration: Option<&PyCalibration>,
) -> PyResult<Bound<'py, PyAny>> {
    use accelcal::noise::report::{
        accel_unit_scale, gyro_unit_scale, kalibr_yaml, noise_report, to_json,
    };
    let acc = vectors("acc", &acc)?;
    let gyro = gyro.as_ref().map(|g| vectors("gyro", g)).transpose()?;
    let log = log_of(acc, gyro, None, t.map(|t| t.as_array().to_vec()), rate)?;
    let cal = calibration.map(|c| &c.inner);
    let accel_scale = match cal {
        Some(_) => None,
        None => Some(accel_unit_scale(unit).ok_or_else(|| {
            error(format!(
                "unit must be m/s^2 or g, not '{unit}' (raw readings: pass calibration=…)"
            ))
        })?),
    };
    let gyro_scale = gyro_unit_scale(gyro_unit).ok_or_else(|| {
        error(format!(
            "gyro_unit must be rad/s or deg/s, not '{gyro_unit}'"
        ))
    })?;
    let report = py
        .detach(|| noise_report(log, rate, accel_scale, cal, gyro_scale))
        .map_err(error)?;
    let mut v = to_json(&report);
    v["kalibr_yaml"] = serde_json::Value::from(kalibr_yaml(&report));
    v["warnings"] = serde_json::Value::from(report.warnings.clone());
    to_python(py, &v)
}

/// Reads a log file as the command reads it: a text log, or a recorder's file (ROS bag, MCAP,
/// db3, PX4 ULog, NovAtel ASCII) told by its first bytes. A dict: "t" (s, or None), "acc"
/// and "gyro" (`(n, 3)` arrays as the file holds them; a recorder's in m/s² and rad/s;
/// "gyro" None without one), "said" (what was read, or None for a text log), "device_ids"
/// ({"accel", "gyro", "mag"}: ints or None), "columns" ({"mx", "my", "mz", "temp"} present
/// in the file: {"unit", "from", "values"}) and "notes" (what the reader warned of).
#[pyfunction]
#[pyo3(signature = (path, *, topic=None, instance=None, imu_type=None))]
fn read_log<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    topic: Option<Vec<String>>,
    instance: Option<u32>,
    imu_type: Option<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let how = accelcal::io::log::LogFormat {
        topics: topic.unwrap_or_default(),
        instance,
        imu_type,
        ..Default::default()
    };
    let (log, preamble) = py
        .detach(|| accelcal::io::log::read_sensor_log(&path, &how))
        .map_err(error)?;
    let d = PyDict::new(py);
    d.set_item("t", log.t.clone().map(|t| t.into_pyarray(py)))?;
    d.set_item("acc", to_array(py, &log.accel))?;
    d.set_item("gyro", log.gyro.as_ref().map(|g| to_array(py, g)))?;
    d.set_item("notes", log.notes.clone())?;
    let source = preamble.source;
    d.set_item("said", source.as_ref().map(|s| s.said.clone()))?;
    let ids = source.as_ref().map(|s| s.device_ids).unwrap_or_default();
    let id = PyDict::new(py);
    id.set_item("accel", ids.accel)?;
    id.set_item("gyro", ids.gyro)?;
    id.set_item("mag", ids.mag)?;
    d.set_item("device_ids", id)?;
    let columns = PyDict::new(py);
    for c in source.iter().flat_map(|s| &s.columns) {
        let col = PyDict::new(py);
        col.set_item("unit", c.unit)?;
        col.set_item("from", c.from.clone())?;
        col.set_item("values", c.values.clone().into_pyarray(py))?;
        columns.set_item(c.name, col)?;
    }
    d.set_item("columns", columns)?;
    Ok(d)
}

/// accelcal: IMU calibration without a turntable.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("Error", m.py().get_type::<Error>())?;
    m.add_class::<PyCalibration>()?;
    m.add_function(wrap_pyfunction!(calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(detect, m)?)?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(noise, m)?)?;
    m.add_function(wrap_pyfunction!(read_log, m)?)?;
    Ok(())
}
