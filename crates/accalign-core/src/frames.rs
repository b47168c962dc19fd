//! Reference frames carried in the type of every public vector (conventions §1).
//!
//! A [`Vector<F>`] is three `f64` components in frame `F`; a [`Rotation<From, To>`] turns a
//! `Vector<From>` into a `Vector<To>`. Adding a body vector to a NED vector, or rotating with
//! the wrong matrix, does not compile:
//!
//! ```compile_fail
//! use accalign_core::frames::{Body, Ned, Vector};
//! let a = Vector::<Ned>::new(0.0, 0.0, 9.8);
//! let b = Vector::<Body>::new(0.0, 0.0, 9.8);
//! let _ = a + b; // error: the frames differ
//! ```
//!
//! | frame | axes | where it is used |
//! | --- | --- | --- |
//! | [`Ned`] | north, east, down along the WGS-84 ellipsoid normal | navigation frame n of the core |
//! | [`Enu`] | east, north, up | ROS world frames (REP-103), converted at the I/O boundary |
//! | [`Body`] | forward, right, down (FRD) | the triad's body frame b of the core |
//! | [`Flu`] | forward, left, up | ROS body frames (REP-103), converted at the I/O boundary |
//! | [`Ecef`] | Earth-centred, Earth-fixed; z along the polar axis | theory §5.1 frame e |

use core::fmt;
use core::marker::PhantomData;
use core::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};

/// A right-handed Cartesian frame, as a zero-sized marker type.
pub trait Frame: Copy + fmt::Debug + Default + PartialEq + 'static {
    /// Short name used in messages and reports, e.g. `"NED"`.
    const NAME: &'static str;
}

macro_rules! frame {
    ($(#[$doc:meta])* $name:ident, $text:literal) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
        pub struct $name;
        impl Frame for $name {
            const NAME: &'static str = $text;
        }
    };
}

frame!(
    /// Local geodetic north-east-down frame (conventions §1, frame n).
    Ned,
    "NED"
);
frame!(
    /// Local geodetic east-north-up frame (REP-103 world frame).
    Enu,
    "ENU"
);
frame!(
    /// Triad body frame, forward-right-down (conventions §1, frame b).
    Body,
    "FRD"
);
frame!(
    /// ROS body frame, forward-left-up (REP-103).
    Flu,
    "FLU"
);
frame!(
    /// Earth-centred Earth-fixed frame (theory §5.1, frame e).
    Ecef,
    "ECEF"
);

/// Three components in frame `F`. Units are those of the quantity (m, m/s, m/s², rad/s);
/// the function returning or taking the vector names them (conventions §1).
///
/// # Examples
///
/// A 3-4-5 triangle, and north × east = down in the right-handed NED frame:
///
/// ```
/// use accalign_core::frames::{Ned, Vector};
/// use approx::assert_relative_eq;
///
/// let v = Vector::<Ned>::new(3.0, 4.0, 0.0); // m/s
/// assert_relative_eq!(v.norm(), 5.0, max_relative = 1e-15);
/// assert_relative_eq!(v.dot(&Vector::new(1.0, 0.0, 0.0)), 3.0, max_relative = 1e-15);
/// let (north, east) = (Vector::<Ned>::new(1.0, 0.0, 0.0), Vector::new(0.0, 1.0, 0.0));
/// assert_eq!(north.cross(&east), Vector::new(0.0, 0.0, 1.0));
/// assert_eq!((v * 2.0 - v).to_array(), [3.0, 4.0, 0.0]);
/// ```
#[derive(Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(transparent))]
pub struct Vector<F: Frame> {
    v: Vector3<f64>,
    #[cfg_attr(feature = "serde", serde(skip))]
    frame: PhantomData<F>,
}

impl<F: Frame> fmt::Debug for Vector<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}[{}, {}, {}]", F::NAME, self.v.x, self.v.y, self.v.z)
    }
}

impl<F: Frame> Default for Vector<F> {
    fn default() -> Self {
        Self::zeros()
    }
}

impl<F: Frame> Vector<F> {
    /// The vector with components `(x, y, z)` along the axes of `F`.
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Self::from_nalgebra(Vector3::new(x, y, z))
    }

    /// The zero vector.
    pub const fn zeros() -> Self {
        Self::new(0.0, 0.0, 0.0)
    }

    /// Wraps a nalgebra vector whose components are already in frame `F`.
    pub const fn from_nalgebra(v: Vector3<f64>) -> Self {
        Self {
            v,
            frame: PhantomData,
        }
    }

    /// The components as a nalgebra vector (the frame is dropped).
    pub const fn as_nalgebra(&self) -> &Vector3<f64> {
        &self.v
    }

    /// The components as an array `[x, y, z]`.
    pub fn to_array(&self) -> [f64; 3] {
        [self.v.x, self.v.y, self.v.z]
    }

    /// First component.
    pub fn x(&self) -> f64 {
        self.v.x
    }

    /// Second component.
    pub fn y(&self) -> f64 {
        self.v.y
    }

    /// Third component.
    pub fn z(&self) -> f64 {
        self.v.z
    }

    /// Euclidean norm.
    pub fn norm(&self) -> f64 {
        self.v.norm()
    }

    /// Dot product with another vector of the same frame.
    pub fn dot(&self, other: &Self) -> f64 {
        self.v.dot(&other.v)
    }

    /// Cross product `self × other` in the same (right-handed) frame.
    pub fn cross(&self, other: &Self) -> Self {
        Self::from_nalgebra(self.v.cross(&other.v))
    }

    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        self.v.iter().all(|c| c.is_finite())
    }
}

impl Vector<Ned> {
    /// North component.
    pub fn north(&self) -> f64 {
        self.v.x
    }
    /// East component.
    pub fn east(&self) -> f64 {
        self.v.y
    }
    /// Down component.
    pub fn down(&self) -> f64 {
        self.v.z
    }
    /// The same physical vector in ENU axes: `(e, n, −d)`.
    ///
    /// # Examples
    ///
    /// Gravity 9.8 m/s² down is 9.8 m/s² along −up; axis swaps are exact:
    ///
    /// ```
    /// use accalign_core::frames::{Enu, Ned, Vector};
    ///
    /// let v = Vector::<Ned>::new(1.0, 2.0, 9.8);
    /// assert_eq!(v.to_enu(), Vector::<Enu>::new(2.0, 1.0, -9.8));
    /// assert_eq!(v.to_enu().to_ned(), v);
    /// ```
    pub fn to_enu(&self) -> Vector<Enu> {
        Vector::new(self.v.y, self.v.x, -self.v.z)
    }
}

impl Vector<Enu> {
    /// The same physical vector in NED axes: `(n, e, −u)`.
    pub fn to_ned(&self) -> Vector<Ned> {
        Vector::new(self.v.y, self.v.x, -self.v.z)
    }
}

impl Vector<Body> {
    /// The same physical vector in FLU axes: `(x, −y, −z)`.
    ///
    /// # Examples
    ///
    /// Forward stays forward; right is minus left, down minus up (exact):
    ///
    /// ```
    /// use accalign_core::frames::{Body, Flu, Vector};
    ///
    /// let f = Vector::<Body>::new(0.1, 0.2, -9.8); // a level triad at rest, m/s²
    /// assert_eq!(f.to_flu(), Vector::<Flu>::new(0.1, -0.2, 9.8));
    /// assert_eq!(f.to_flu().to_frd(), f);
    /// ```
    pub fn to_flu(&self) -> Vector<Flu> {
        Vector::new(self.v.x, -self.v.y, -self.v.z)
    }
}

impl Vector<Flu> {
    /// The same physical vector in FRD axes: `(x, −y, −z)`.
    pub fn to_frd(&self) -> Vector<Body> {
        Vector::new(self.v.x, -self.v.y, -self.v.z)
    }
}

impl<F: Frame> Add for Vector<F> {
    type Output = Self;
    fn add(self, rhs: Self) -> Self {
        Self::from_nalgebra(self.v + rhs.v)
    }
}

impl<F: Frame> AddAssign for Vector<F> {
    fn add_assign(&mut self, rhs: Self) {
        self.v += rhs.v;
    }
}

impl<F: Frame> Sub for Vector<F> {
    type Output = Self;
    fn sub(self, rhs: Self) -> Self {
        Self::from_nalgebra(self.v - rhs.v)
    }
}

impl<F: Frame> SubAssign for Vector<F> {
    fn sub_assign(&mut self, rhs: Self) {
        self.v -= rhs.v;
    }
}

impl<F: Frame> Neg for Vector<F> {
    type Output = Self;
    fn neg(self) -> Self {
        Self::from_nalgebra(-self.v)
    }
}

impl<F: Frame> Mul<f64> for Vector<F> {
    type Output = Self;
    fn mul(self, rhs: f64) -> Self {
        Self::from_nalgebra(self.v * rhs)
    }
}

impl<F: Frame> Mul<Vector<F>> for f64 {
    type Output = Vector<F>;
    fn mul(self, rhs: Vector<F>) -> Vector<F> {
        rhs * self
    }
}

/// The three angles of the aerospace 3-2-1 sequence (rad): yaw ψ about z, then pitch θ about
/// the new y, then roll φ about the new x; for `C_b^n` heading, elevation and bank (conventions
/// §1). Named so that no call mixes up their order.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RollPitchYaw {
    /// Roll φ (rad).
    pub roll_rad: f64,
    /// Pitch θ (rad).
    pub pitch_rad: f64,
    /// Yaw ψ (rad).
    pub yaw_rad: f64,
}

impl RollPitchYaw {
    /// From roll, pitch and yaw in degrees (as command lines and reports give them).
    pub fn from_degrees(roll_deg: f64, pitch_deg: f64, yaw_deg: f64) -> Self {
        Self {
            roll_rad: roll_deg.to_radians(),
            pitch_rad: pitch_deg.to_radians(),
            yaw_rad: yaw_deg.to_radians(),
        }
    }

    /// Only a yaw (rad): a level rotation about the vertical.
    pub fn yaw(yaw_rad: f64) -> Self {
        Self {
            yaw_rad,
            ..Self::default()
        }
    }
}

/// A matrix that is not a proper rotation (see [`Rotation::from_matrix`]).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error(
    "not a rotation matrix (orthonormal, det +1): max|M^T M - I| = {orthonormality_error:e}, det = {determinant}"
)]
pub struct NotARotation {
    /// `max |Mᵀ M − I|`.
    pub orthonormality_error: f64,
    /// `det M`.
    pub determinant: f64,
}

/// A proper rotation taking vectors in frame `From` to frame `To`: the direction cosine matrix
/// `C_From^To` of Groves' notation. `Rotation<Body, Ned>` is `C_b^n` (conventions §1).
///
/// # Examples
///
/// A level body heading east (yaw 90°): its forward axis points east, its right axis south,
/// so a body vector (2, 1, 9.8) is (−1, 2, 9.8) in NED; the inverse `C_n^b` undoes it.
///
/// ```
/// use accalign_core::frames::{Body, Ned, Rotation, Vector, RollPitchYaw};
/// use approx::assert_relative_eq;
/// use nalgebra::Vector3;
///
/// let c_bn = Rotation::<Body, Ned>::from_roll_pitch_yaw(RollPitchYaw::yaw(90f64.to_radians()));
/// let v_n = c_bn * Vector::<Body>::new(2.0, 1.0, 9.8);
/// assert_relative_eq!(*v_n.as_nalgebra(), Vector3::new(-1.0, 2.0, 9.8), epsilon = 1e-15);
/// let v_b = c_bn.inverse() * v_n;
/// assert_relative_eq!(*v_b.as_nalgebra(), Vector3::new(2.0, 1.0, 9.8), epsilon = 1e-15);
/// ```
#[derive(Clone, Copy, PartialEq)]
pub struct Rotation<From: Frame, To: Frame> {
    r: Rotation3<f64>,
    frames: PhantomData<(From, To)>,
}

impl<From: Frame, To: Frame> fmt::Debug for Rotation<From, To> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "Rotation<{}→{}>{:?}",
            From::NAME,
            To::NAME,
            self.r.matrix()
        )
    }
}

impl<From: Frame, To: Frame> Rotation<From, To> {
    /// The identity: the two frames' axes coincide.
    pub fn identity() -> Self {
        Self::from_nalgebra(Rotation3::identity())
    }

    /// Wraps a nalgebra rotation that maps `From` components to `To` components.
    pub const fn from_nalgebra(r: Rotation3<f64>) -> Self {
        Self {
            r,
            frames: PhantomData,
        }
    }

    /// From a Hamilton unit quaternion `q` with `v_To = q v_From q*`, given as `(w, x, y, z)`.
    /// The quaternion is normalised; `None` if its norm is zero or not finite.
    ///
    /// # Examples
    ///
    /// `(cos 45°, 0, 0, sin 45°)` is a turn of 90° about z (down for `C_b^n`), the same as yaw
    /// 90°: forward goes to east. The norm does not matter.
    ///
    /// ```
    /// use accalign_core::frames::{Body, Ned, Rotation, Vector};
    /// use approx::assert_relative_eq;
    /// use nalgebra::Vector3;
    ///
    /// let c = core::f64::consts::FRAC_1_SQRT_2;
    /// let q = Rotation::<Body, Ned>::from_quaternion_wxyz(2.0 * c, 0.0, 0.0, 2.0 * c);
    /// let c_bn = q.expect("non-zero, finite quaternion");
    /// let east = c_bn * Vector::new(1.0, 0.0, 0.0);
    /// assert_relative_eq!(*east.as_nalgebra(), Vector3::new(0.0, 1.0, 0.0), epsilon = 1e-15);
    /// assert!(Rotation::<Body, Ned>::from_quaternion_wxyz(0.0, 0.0, 0.0, 0.0).is_none());
    /// ```
    pub fn from_quaternion_wxyz(w: f64, x: f64, y: f64, z: f64) -> Option<Self> {
        let q = Quaternion::new(w, x, y, z);
        let n = q.norm();
        if !(n.is_finite() && n > 0.0) {
            return None;
        }
        Some(Self::from_nalgebra(
            UnitQuaternion::new_normalize(q).to_rotation_matrix(),
        ))
    }

    /// From roll φ, pitch θ, yaw ψ (rad), the aerospace 3-2-1 sequence: `C = Rz(ψ) Ry(θ) Rx(φ)`,
    /// which for `Rotation<Body, Ned>` is the usual `C_b^n` of heading ψ, pitch θ, roll φ.
    ///
    /// # Examples
    ///
    /// Nose up 30°: the forward axis is (cos 30°, 0, −sin 30°) in NED; rolled right 30°, the
    /// body's down axis leans west, (0, −sin 30°, cos 30°).
    ///
    /// ```
    /// use accalign_core::frames::{Body, Ned, Rotation, Vector, RollPitchYaw};
    /// use approx::assert_relative_eq;
    /// use nalgebra::Vector3;
    ///
    /// let (s, c) = (0.5, 0.75f64.sqrt()); // sin 30°, cos 30°
    /// let pitch = Rotation::<Body, Ned>::from_roll_pitch_yaw(RollPitchYaw { roll_rad: 0.0, pitch_rad: 30f64.to_radians(), yaw_rad: 0.0 });
    /// let fwd = pitch * Vector::new(1.0, 0.0, 0.0);
    /// assert_relative_eq!(*fwd.as_nalgebra(), Vector3::new(c, 0.0, -s), epsilon = 1e-15);
    /// let roll = Rotation::<Body, Ned>::from_roll_pitch_yaw(RollPitchYaw { roll_rad: 30f64.to_radians(), pitch_rad: 0.0, yaw_rad: 0.0 });
    /// let down = roll * Vector::new(0.0, 0.0, 1.0);
    /// assert_relative_eq!(*down.as_nalgebra(), Vector3::new(0.0, -s, c), epsilon = 1e-15);
    /// ```
    pub fn from_roll_pitch_yaw(a: RollPitchYaw) -> Self {
        Self::from_nalgebra(Rotation3::from_euler_angles(
            a.roll_rad,
            a.pitch_rad,
            a.yaw_rad,
        ))
    }

    /// From a 3×3 matrix that must already be orthonormal with determinant +1; not checked.
    pub fn from_matrix_unchecked(m: Matrix3<f64>) -> Self {
        Self::from_nalgebra(Rotation3::from_matrix_unchecked(m))
    }

    /// From a 3×3 matrix checked to be a proper rotation: `max |Mᵀ M − I| ≤ tol` and
    /// `det M > 0` (a NaN fails both).
    ///
    /// # Examples
    ///
    /// ```
    /// use accalign_core::frames::{Body, Ned, Rotation};
    /// use nalgebra::Matrix3;
    ///
    /// let yaw_90 = Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    /// assert!(Rotation::<Body, Ned>::from_matrix(yaw_90, 1e-9).is_ok());
    /// let mirror = Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0);
    /// let e = Rotation::<Body, Ned>::from_matrix(mirror, 1e-9).unwrap_err();
    /// assert_eq!(e.determinant, -1.0);
    /// assert!(Rotation::<Body, Ned>::from_matrix(yaw_90 * 1.01, 1e-9).is_err());
    /// ```
    pub fn from_matrix(m: Matrix3<f64>, tol: f64) -> Result<Self, NotARotation> {
        let orthonormality_error = (m.transpose() * m - Matrix3::identity()).abs().max();
        let determinant = m.determinant();
        if orthonormality_error <= tol && determinant > 0.0 {
            Ok(Self::from_matrix_unchecked(m))
        } else {
            Err(NotARotation {
                orthonormality_error,
                determinant,
            })
        }
    }

    /// The rotation as a nalgebra value.
    pub const fn as_nalgebra(&self) -> &Rotation3<f64> {
        &self.r
    }

    /// The direction cosine matrix `C_From^To`.
    pub fn matrix(&self) -> &Matrix3<f64> {
        self.r.matrix()
    }

    /// The inverse (transpose), `C_To^From`.
    pub fn inverse(&self) -> Rotation<To, From> {
        Rotation::from_nalgebra(self.r.inverse())
    }

    /// Roll, pitch, yaw (rad) of the 3-2-1 sequence (see [`Self::from_roll_pitch_yaw`]).
    pub fn roll_pitch_yaw(&self) -> RollPitchYaw {
        let (roll_rad, pitch_rad, yaw_rad) = self.r.euler_angles();
        RollPitchYaw {
            roll_rad,
            pitch_rad,
            yaw_rad,
        }
    }

    /// Hamilton unit quaternion `(w, x, y, z)` of this rotation.
    pub fn quaternion_wxyz(&self) -> [f64; 4] {
        let q = UnitQuaternion::from_rotation_matrix(&self.r);
        [q.w, q.i, q.j, q.k]
    }

    /// Rotates a vector from `From` into `To`.
    pub fn apply(&self, v: &Vector<From>) -> Vector<To> {
        Vector::from_nalgebra(self.r * v.v)
    }

    /// Composition: first `self` (`From → To`), then `next` (`To → Next`).
    ///
    /// # Examples
    ///
    /// Yaw 30° then a further 60° about the same down axis is yaw 90°: forward goes to east.
    ///
    /// ```
    /// use accalign_core::frames::{Body, Ned, Rotation, Vector, RollPitchYaw};
    /// use approx::assert_relative_eq;
    /// use nalgebra::Vector3;
    ///
    /// let yaw30 = Rotation::<Body, Ned>::from_roll_pitch_yaw(RollPitchYaw::yaw(30f64.to_radians()));
    /// let yaw60 = Rotation::<Ned, Ned>::from_roll_pitch_yaw(RollPitchYaw::yaw(60f64.to_radians()));
    /// let east = yaw30.and_then(&yaw60) * Vector::new(1.0, 0.0, 0.0);
    /// assert_relative_eq!(*east.as_nalgebra(), Vector3::new(0.0, 1.0, 0.0), epsilon = 1e-15);
    /// ```
    pub fn and_then<Next: Frame>(&self, next: &Rotation<To, Next>) -> Rotation<From, Next> {
        Rotation::from_nalgebra(next.r * self.r)
    }
}

impl<From: Frame, To: Frame> Mul<Vector<From>> for Rotation<From, To> {
    type Output = Vector<To>;
    fn mul(self, rhs: Vector<From>) -> Vector<To> {
        self.apply(&rhs)
    }
}

impl<From: Frame, To: Frame> Mul<Vector<From>> for &Rotation<From, To> {
    type Output = Vector<To>;
    fn mul(self, rhs: Vector<From>) -> Vector<To> {
        self.apply(&rhs)
    }
}

impl<A: Frame, B: Frame, C: Frame> Mul<Rotation<A, B>> for Rotation<B, C> {
    type Output = Rotation<A, C>;
    fn mul(self, rhs: Rotation<A, B>) -> Rotation<A, C> {
        rhs.and_then(&self)
    }
}

/// `C_Enu^Ned`: swap the horizontal axes and flip the vertical (conventions §1).
///
/// # Examples
///
/// The same as [`Vector::to_ned`], exactly:
///
/// ```
/// use accalign_core::frames::{Enu, Ned, Vector, enu_to_ned};
///
/// let up = Vector::<Enu>::new(0.0, 0.0, 9.8);
/// assert_eq!(enu_to_ned() * up, Vector::<Ned>::new(0.0, 0.0, -9.8));
/// assert_eq!(enu_to_ned() * Vector::new(1.0, 2.0, 3.0), Vector::new(2.0, 1.0, -3.0));
/// ```
pub fn enu_to_ned() -> Rotation<Enu, Ned> {
    Rotation::from_matrix_unchecked(Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0))
}

/// `C_Flu^Body`: FLU to FRD, flip y and z.
pub fn flu_to_frd() -> Rotation<Flu, Body> {
    Rotation::from_matrix_unchecked(Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)))
}

/// `C_b^n` from a ROS orientation: the quaternion of body FLU in world ENU (REP-103),
/// `C_flu^enu`, turned into `C_frd^ned = C_enu^ned C_flu^enu C_frd^flu` (conventions §1).
///
/// # Examples
///
/// A ROS body at the identity faces east (REP-103); yawed 90° left about up it faces north,
/// and the FRD forward axis is then north in NED:
///
/// ```
/// use accalign_core::frames::{Rotation, Vector, body_to_ned_from_ros};
/// use approx::assert_relative_eq;
/// use nalgebra::Vector3;
///
/// let forward = Vector::new(1.0, 0.0, 0.0);
/// let east = body_to_ned_from_ros(&Rotation::identity()) * forward;
/// assert_relative_eq!(*east.as_nalgebra(), Vector3::new(0.0, 1.0, 0.0), epsilon = 1e-15);
/// let c = core::f64::consts::FRAC_1_SQRT_2;
/// let q = Rotation::from_quaternion_wxyz(c, 0.0, 0.0, c).expect("unit quaternion");
/// let north = body_to_ned_from_ros(&q) * forward;
/// assert_relative_eq!(*north.as_nalgebra(), Vector3::new(1.0, 0.0, 0.0), epsilon = 1e-15);
/// ```
pub fn body_to_ned_from_ros(q_enu_flu: &Rotation<Flu, Enu>) -> Rotation<Body, Ned> {
    flu_to_frd()
        .inverse()
        .and_then(q_enu_flu)
        .and_then(&enu_to_ned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_swaps_round_trip() {
        let v = Vector::<Ned>::new(1.0, 2.0, 3.0);
        assert_eq!(v.to_enu().to_ned(), v);
        assert_eq!(enu_to_ned() * v.to_enu(), v);
        let b = Vector::<Body>::new(1.0, 2.0, 3.0);
        assert_eq!(flu_to_frd() * b.to_flu(), b);
    }

    #[test]
    fn ros_identity_orientation_is_east_facing_level() {
        // A ROS body at identity faces east (x_flu = east) and is level.
        let c = body_to_ned_from_ros(&Rotation::identity());
        let forward = c * Vector::<Body>::new(1.0, 0.0, 0.0);
        let down = c * Vector::<Body>::new(0.0, 0.0, 1.0);
        assert!((forward - Vector::new(0.0, 1.0, 0.0)).norm() < 1e-15);
        assert!((down - Vector::new(0.0, 0.0, 1.0)).norm() < 1e-15);
    }
}
