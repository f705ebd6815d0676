//! The 24-position verification (§7.1, Tables 5–7): calibrated specific force against the
//! known orientations, error per axis and position in mg, and its statistics. A gauge-fixed
//! calibration lives in a frame rotated from the turntable's; that rotation is estimated
//! (Wahba's problem) and the errors are shown with and without it.

use crate::coefficients::Coefficients;
use crate::error::{Error, Result};
use crate::model::Inverse;
use crate::positions::Positions;
use nalgebra::{Matrix3, Rotation3, Vector3};

/// One verified position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VerifiedPosition {
    /// Theoretical specific force (m/s²).
    pub theoretical: Vector3<f64>,
    /// Calculated specific force (m/s²), in the calibrated frame (after the alignment when
    /// one is applied).
    pub calculated: Vector3<f64>,
    /// calculated − theoretical (mg).
    pub error_mg: Vector3<f64>,
}

impl VerifiedPosition {
    /// The row of Tables 5–6: theoretical (m/s²), calculated (m/s²), error (mg), x y z each.
    pub fn row(&self) -> [f64; 9] {
        let (t, c, e) = (&self.theoretical, &self.calculated, &self.error_mg);
        [t.x, t.y, t.z, c.x, c.y, c.z, e.x, e.y, e.z]
    }
}

/// Mean and sample standard deviation (n − 1) per axis of the errors (mg).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorStats {
    /// Mean error per axis (mg).
    pub mean_mg: Vector3<f64>,
    /// Standard deviation per axis (mg).
    pub std_mg: Vector3<f64>,
}

impl ErrorStats {
    /// The statistics of `errors`.
    pub fn of(errors: impl Iterator<Item = Vector3<f64>> + Clone) -> ErrorStats {
        let n = errors.clone().count() as f64;
        let mean = errors.clone().fold(Vector3::zeros(), |s, e| s + e) / n;
        let var = errors.fold(Vector3::zeros(), |s, e| s + (e - mean).map(|v| v * v)) / (n - 1.0);
        ErrorStats {
            mean_mg: mean,
            std_mg: var.map(f64::sqrt),
        }
    }
}

/// A verification.
#[derive(Clone, Debug)]
pub struct Verification {
    /// Per position, with the alignment applied when `aligned`.
    pub positions: Vec<VerifiedPosition>,
    /// Statistics of `positions`.
    pub stats: ErrorStats,
    /// Statistics without the alignment: the calibrated frame as it is.
    pub unaligned: ErrorStats,
    /// Statistics after removing the rotation, whatever `aligned` says: the calibration's error
    /// apart from its frame's orientation, which no gravity-only calibration determines (a
    /// gauge-fixed model puts it in gauge12's frame, paper15 leaves it where its start was).
    pub rotation_removed: ErrorStats,
    /// The rotation from the calibrated to the known frame, as estimated (Wahba).
    pub rotation: Matrix3<f64>,
    /// Its angle (arcsec).
    pub rotation_arcsec: f64,
    /// Whether `positions` are aligned.
    pub aligned: bool,
    /// The m/s² of one g used for `positions`.
    pub g_local: f64,
}

impl Verification {
    /// The error per position (mg) after removing the rotation, whatever `aligned` says (the
    /// errors behind [`Verification::rotation_removed`]).
    pub fn rotation_removed_errors_mg(&self) -> Vec<Vector3<f64>> {
        let r = if self.aligned {
            Matrix3::identity()
        } else {
            self.rotation
        };
        self.positions
            .iter()
            .map(|p| (r * p.calculated - p.theoretical) / self.g_local * 1e3)
            .collect()
    }
}

/// The rotation R minimizing Σ_j |u_j − R·v_j|² (Wahba's problem, by SVD).
pub fn wahba(u: &[Vector3<f64>], v: &[Vector3<f64>]) -> Matrix3<f64> {
    let b: Matrix3<f64> = u.iter().zip(v).map(|(u, v)| u * v.transpose()).sum();
    let svd = b.svd(true, true);
    let (uu, vt) = (svd.u.expect("U"), svd.v_t.expect("Vᵀ"));
    let d = (uu * vt).determinant().signum();
    uu * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * vt
}

/// Verifies coefficients `c` on `positions` (which need known orientations), with one g =
/// `g_local` m/s². With `align`, the calibrated vectors are first rotated into the known frame
/// by the Wahba rotation (for gauge-fixed calibrations).
pub fn verify(
    c: &Coefficients,
    positions: &Positions,
    g_local: f64,
    align: bool,
) -> Result<Verification> {
    let known = positions.known().ok_or_else(|| {
        Error::Data(
            "verification needs the known orientation (columns ux, uy, uz) of every position"
                .into(),
        )
    })?;
    if known.len() < 2 {
        return Err(Error::Data(
            "verification needs at least two positions".into(),
        ));
    }
    let inv = Inverse::new(c)?;
    let calibrated: Vec<Vector3<f64>> = positions
        .items
        .iter()
        .map(|p| inv.apply(&p.n))
        .collect::<std::result::Result<_, _>>()?;
    let rotation = wahba(&known, &calibrated);
    let rotation_arcsec = Rotation3::from_matrix_unchecked(rotation)
        .angle()
        .to_degrees()
        * 3600.0;
    let error_mg = |a: &Vector3<f64>, k: &Vector3<f64>| (a - k) * 1e3;
    let unaligned = ErrorStats::of(calibrated.iter().zip(&known).map(|(a, k)| error_mg(a, k)));
    let rotation_removed = ErrorStats::of(
        calibrated
            .iter()
            .zip(&known)
            .map(|(a, k)| error_mg(&(rotation * a), k)),
    );
    let positions: Vec<VerifiedPosition> = calibrated
        .iter()
        .zip(&known)
        .map(|(a, k)| {
            let a = if align { rotation * a } else { *a };
            VerifiedPosition {
                theoretical: k * g_local,
                calculated: a * g_local,
                error_mg: error_mg(&a, k),
            }
        })
        .collect();
    let stats = ErrorStats::of(positions.iter().map(|p| p.error_mg));
    Ok(Verification {
        positions,
        stats,
        unaligned,
        rotation_removed,
        rotation,
        rotation_arcsec,
        aligned: align,
        g_local,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rotated_frame_is_shown_with_and_without_its_rotation_whatever_align_says() {
        use crate::coefficients::TABLE2;
        use crate::simulate::{noise_rng, simulate_positions};
        // Table 2's own gauge12 form calibrates its noise-free data perfectly but for the
        // 146.5″ rotation of gauge12's frame: large errors as calibrated, none once removed.
        let data = simulate_positions(
            &TABLE2,
            &crate::schedule::paper24(),
            0.0,
            &mut noise_rng(1, 0),
        );
        let gauged = crate::gauge::to_gauge12(&TABLE2).unwrap().coefficients;
        for align in [false, true] {
            let v = verify(&gauged, &data, 9.8, align).unwrap();
            assert!(
                (v.rotation_arcsec - 146.5).abs() < 0.5,
                "{}",
                v.rotation_arcsec
            );
            assert!(v.unaligned.std_mg.amax() > 0.1, "{:?}", v.unaligned);
            // K2 in the rotated frame leaves ≲ 1e-9 g = 1e-6 mg.
            assert!(
                v.rotation_removed.std_mg.amax() < 1e-5,
                "{:?}",
                v.rotation_removed
            );
            let removed = v.rotation_removed_errors_mg();
            assert!(removed.iter().all(|e| e.amax() < 1e-5), "{removed:?}");
            let shown = if align {
                &v.rotation_removed
            } else {
                &v.unaligned
            };
            assert_eq!(&v.stats, shown);
        }
    }

    #[test]
    fn wahba_recovers_a_known_rotation() {
        let r = Rotation3::from_euler_angles(1e-3, -2e-3, 0.5e-3).into_inner();
        let v: Vec<_> = crate::schedule::paper24();
        let u: Vec<_> = v.iter().map(|x| r * x).collect();
        assert!((wahba(&u, &v) - r).amax() < 1e-15);
    }
}
