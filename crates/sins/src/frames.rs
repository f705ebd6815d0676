//! Vectors and rotations that carry their frame in the type.
//!
//! The idea is sguaba's: a vector in the navigation frame and one in the body frame are different
//! types, and the only way from one to the other is a [`Rotation`] whose type names both frames.
//! Mixing up `C_b^n` and `C_n^b` then fails to compile instead of producing a plausible but wrong
//! navigation solution. The wrappers are `#[repr(transparent)]` and `Copy`, so they cost nothing.

use std::fmt;
use std::marker::PhantomData;
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// A reference frame, used only as a type-level marker.
pub trait Frame: Copy + Clone + fmt::Debug + Default + PartialEq + 'static {
    /// Short name for debug output.
    const NAME: &'static str;
}

/// The local-level navigation frame: x North, y East, z Down (NED), at the vehicle's position.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Ned;

/// The body (sensor) frame: x Forward, y Right, z Down (FRD).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Body;

impl Frame for Ned {
    const NAME: &'static str = "NED";
}
impl Frame for Body {
    const NAME: &'static str = "FRD body";
}

/// A 3-vector whose components are resolved in frame `F`.
///
/// The unit is the unit of the quantity it holds (rad/s for a rate, m/s² for a specific force…);
/// each use documents it.
#[repr(transparent)]
pub struct Vector<F: Frame> {
    inner: Vector3<f64>,
    frame: PhantomData<F>,
}

/// A vector resolved in the NED navigation frame.
pub type NedVector = Vector<Ned>;
/// A vector resolved in the FRD body frame.
pub type BodyVector = Vector<Body>;

// Manual impls: derives would demand `F: Copy` etc. on the marker, which is noise for users.
impl<F: Frame> Clone for Vector<F> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<F: Frame> Copy for Vector<F> {}
impl<F: Frame> PartialEq for Vector<F> {
    fn eq(&self, other: &Self) -> bool {
        self.inner == other.inner
    }
}
impl<F: Frame> Default for Vector<F> {
    fn default() -> Self {
        Self::zeros()
    }
}
impl<F: Frame> fmt::Debug for Vector<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "Vector<{}>[{}, {}, {}]",
            F::NAME,
            self.inner.x,
            self.inner.y,
            self.inner.z
        )
    }
}

impl<F: Frame> Vector<F> {
    /// A vector from its three components in frame `F`.
    #[inline]
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Self::from_raw(Vector3::new(x, y, z))
    }

    /// The zero vector.
    #[inline]
    pub const fn zeros() -> Self {
        Self::new(0.0, 0.0, 0.0)
    }

    /// Declares that a bare nalgebra vector holds components in frame `F`.
    ///
    /// This is the one place where a frame is asserted rather than derived; use it at the edges
    /// (sensor input, user configuration).
    #[inline]
    pub const fn from_raw(inner: Vector3<f64>) -> Self {
        Self {
            inner,
            frame: PhantomData,
        }
    }

    /// The bare components (frame information dropped).
    #[inline]
    pub fn raw(&self) -> Vector3<f64> {
        self.inner
    }

    /// First component (North in NED, Forward in FRD).
    #[inline]
    pub fn x(&self) -> f64 {
        self.inner.x
    }
    /// Second component (East in NED, Right in FRD).
    #[inline]
    pub fn y(&self) -> f64 {
        self.inner.y
    }
    /// Third component (Down in both frames).
    #[inline]
    pub fn z(&self) -> f64 {
        self.inner.z
    }

    /// Cross product; both operands must be in the same frame.
    #[inline]
    pub fn cross(&self, other: &Self) -> Self {
        Self::from_raw(self.inner.cross(&other.inner))
    }

    /// Dot product; both operands must be in the same frame.
    #[inline]
    pub fn dot(&self, other: &Self) -> f64 {
        self.inner.dot(&other.inner)
    }

    /// Euclidean norm.
    #[inline]
    pub fn norm(&self) -> f64 {
        self.inner.norm()
    }

    /// Whether all components are finite.
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.inner.iter().all(|c| c.is_finite())
    }
}

impl<F: Frame> Add for Vector<F> {
    type Output = Self;
    #[inline]
    fn add(self, rhs: Self) -> Self {
        Self::from_raw(self.inner + rhs.inner)
    }
}
impl<F: Frame> AddAssign for Vector<F> {
    #[inline]
    fn add_assign(&mut self, rhs: Self) {
        self.inner += rhs.inner;
    }
}
impl<F: Frame> Sub for Vector<F> {
    type Output = Self;
    #[inline]
    fn sub(self, rhs: Self) -> Self {
        Self::from_raw(self.inner - rhs.inner)
    }
}
impl<F: Frame> SubAssign for Vector<F> {
    #[inline]
    fn sub_assign(&mut self, rhs: Self) {
        self.inner -= rhs.inner;
    }
}
impl<F: Frame> Neg for Vector<F> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self::from_raw(-self.inner)
    }
}
impl<F: Frame> Mul<f64> for Vector<F> {
    type Output = Self;
    #[inline]
    fn mul(self, rhs: f64) -> Self {
        Self::from_raw(self.inner * rhs)
    }
}
impl<F: Frame> Mul<Vector<F>> for f64 {
    type Output = Vector<F>;
    #[inline]
    fn mul(self, rhs: Vector<F>) -> Vector<F> {
        Vector::from_raw(rhs.inner * self)
    }
}

/// The rotation that re-resolves a vector from frame `From` into frame `To` (the direction-cosine
/// matrix `C_From^To`), stored as a unit quaternion `q_From^To`.
///
/// `Rotation<Body, Ned>` is the attitude `C_b^n`; its [`inverse`](Rotation::inverse) is `C_n^b`.
#[repr(transparent)]
pub struct Rotation<From: Frame, To: Frame> {
    q: UnitQuaternion<f64>,
    frames: PhantomData<(From, To)>,
}

/// The attitude `C_b^n`: body (FRD) to navigation (NED).
pub type Attitude = Rotation<Body, Ned>;

impl<A: Frame, B: Frame> Clone for Rotation<A, B> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<A: Frame, B: Frame> Copy for Rotation<A, B> {}
impl<A: Frame, B: Frame> PartialEq for Rotation<A, B> {
    fn eq(&self, other: &Self) -> bool {
        self.q == other.q
    }
}
impl<A: Frame, B: Frame> fmt::Debug for Rotation<A, B> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let q = self.q.quaternion();
        write!(
            f,
            "Rotation<{} -> {}>[w={}, i={}, j={}, k={}]",
            A::NAME,
            B::NAME,
            q.w,
            q.i,
            q.j,
            q.k
        )
    }
}

impl<A: Frame, B: Frame> Rotation<A, B> {
    /// The identity (the two frames coincide).
    #[inline]
    pub fn identity() -> Self {
        Self::from_raw(UnitQuaternion::identity())
    }

    /// Declares that a bare unit quaternion is `q_A^B` (it maps A-components to B-components).
    #[inline]
    pub fn from_raw(q: UnitQuaternion<f64>) -> Self {
        Self {
            q,
            frames: PhantomData,
        }
    }

    /// Builds `C_A^B` from a matrix whose columns are A's axes resolved in B; the matrix is
    /// re-orthonormalised, so a slightly non-orthogonal estimate is accepted.
    pub fn from_matrix(m: &Matrix3<f64>) -> Self {
        Self::from_raw(UnitQuaternion::from_matrix(m))
    }

    /// The bare quaternion `q_A^B`.
    #[inline]
    pub fn raw(&self) -> UnitQuaternion<f64> {
        self.q
    }

    /// The direction-cosine matrix `C_A^B`.
    #[inline]
    pub fn matrix(&self) -> Matrix3<f64> {
        self.q.to_rotation_matrix().into_inner()
    }

    /// Re-resolves `v` from frame A into frame B.
    #[inline]
    pub fn transform(&self, v: Vector<A>) -> Vector<B> {
        Vector::from_raw(self.q * v.raw())
    }

    /// The reverse rotation `C_B^A`.
    #[inline]
    pub fn inverse(&self) -> Rotation<B, A> {
        Rotation::from_raw(self.q.inverse())
    }

    /// The angle of the rotation taking `self` to `other`, rad (in [0, π]).
    pub fn angle_to(&self, other: &Self) -> f64 {
        self.q.angle_to(&other.q)
    }
}

impl Attitude {
    /// The attitude from roll φ, pitch θ and heading ψ (rad; aerospace Z-Y-X order:
    /// `C_b^n = R_z(ψ) R_y(θ) R_x(φ)`).
    #[inline]
    pub fn from_euler(roll_rad: f64, pitch_rad: f64, heading_rad: f64) -> Self {
        Self::from_raw(UnitQuaternion::from_euler_angles(
            roll_rad,
            pitch_rad,
            heading_rad,
        ))
    }

    /// Roll, pitch and heading (rad), the inverse of [`from_euler`](Self::from_euler).
    #[inline]
    pub fn euler(&self) -> (f64, f64, f64) {
        self.q.euler_angles()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn heading_90_maps_forward_to_east() {
        // Heading +90° (clockwise seen from above in NED) points the nose East: a sign error in
        // the Euler convention would send it West.
        let c_bn = Attitude::from_euler(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        let fwd = BodyVector::new(1.0, 0.0, 0.0);
        let n = c_bn.transform(fwd);
        assert_relative_eq!(n.raw(), Vector3::new(0.0, 1.0, 0.0), epsilon = 1e-15);
        let back = c_bn.inverse().transform(n);
        assert_relative_eq!(back.raw(), fwd.raw(), epsilon = 1e-15);
    }

    #[test]
    fn positive_pitch_raises_the_nose() {
        // Nose up by 10°: the forward axis gets a negative Down component of −sin 10°.
        let c_bn = Attitude::from_euler(0.0, 10f64.to_radians(), 0.0);
        let n = c_bn.transform(BodyVector::new(1.0, 0.0, 0.0));
        assert_relative_eq!(n.z(), -(10f64.to_radians().sin()), epsilon = 1e-15);
        let (r, p, y) = c_bn.euler();
        assert_relative_eq!(p, 10f64.to_radians(), epsilon = 1e-15);
        assert_relative_eq!(r, 0.0, epsilon = 1e-15);
        assert_relative_eq!(y, 0.0, epsilon = 1e-15);
    }
}
