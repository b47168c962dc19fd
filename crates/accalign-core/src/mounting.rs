//! The IMU's mounting from its specific force (theory §13): the rotation that carries the
//! specific force the attitude and the nominal mounting predict onto the one the triad measures,
//! as Wahba's problem over the whole log, its uncertainty, and the nearest of the 24 axis-aligned
//! rotations (an IMU on its side or upside down).
//!
//! With `e_i` the expected specific force `C_n^s (D^n − g^n)` and `f_i` the measured one, both in
//! the sensor axes of the nominal mounting, the fit is the rotation `R` minimising
//! `Σ |f_i − R e_i|²`, i.e. maximising `tr(Rᵀ B)` with `B = Σ f_i e_iᵀ`; the true mounting is
//! then `M Rᵀ` for a nominal `M` (`C_s^b`).

use nalgebra::{Matrix3, Vector3};

use crate::frames::{Body, Rotation, Vector};
use crate::math::{acos, atan2, sqrt};

/// Weight of the identity pairs that make a degenerate fit unique (relative to `tr B`): a
/// rotation the data do not see (about the vertical when the specific force never leaves it)
/// stays at the nominal mounting.
const TIE_WEIGHT: f64 = 1e-9;

/// The running sums of a mounting fit: `B = Σ f eᵀ`, `Σ e eᵀ`, `Σ |f|²`, `Σ |e|²`, `Σ f`, `Σ e`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MountingFit {
    b: Matrix3<f64>,
    ee: Matrix3<f64>,
    ff: f64,
    e2: f64,
    sum_f: Vector3<f64>,
    sum_e: Vector3<f64>,
    n: u64,
}

impl Default for MountingFit {
    fn default() -> Self {
        Self {
            b: Matrix3::zeros(),
            ee: Matrix3::zeros(),
            ff: 0.0,
            e2: 0.0,
            sum_f: Vector3::zeros(),
            sum_e: Vector3::zeros(),
            n: 0,
        }
    }
}

/// A fitted rotation `R` (expected → measured, sensor axes of the nominal mounting).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RotationFit {
    /// `R`, with `f ≈ R e`.
    pub rotation: Rotation<Body, Body>,
    /// White-noise 1-sigma of a small rotation `R exp([δ×])` about each axis of the nominal
    /// sensor axes (rad); infinite about an axis the data do not see.
    pub sigma_rad: [f64; 3],
    /// RMS of the residual `f − R e` per component (m/s²).
    pub residual_rms_mps2: f64,
}

impl MountingFit {
    /// Adds one sample: `measured` and `expected` specific force (m/s², sensor axes).
    pub fn push(&mut self, measured: &Vector<Body>, expected: &Vector<Body>) {
        let (f, e) = (measured.as_nalgebra(), expected.as_nalgebra());
        self.b += f * e.transpose();
        self.ee += e * e.transpose();
        self.ff += f.norm_squared();
        self.e2 += e.norm_squared();
        self.sum_f += f;
        self.sum_e += e;
        self.n += 1;
    }

    /// Adds the samples of `other`.
    pub fn merge(&mut self, other: &Self) {
        self.b += other.b;
        self.ee += other.ee;
        self.ff += other.ff;
        self.e2 += other.e2;
        self.sum_f += other.sum_f;
        self.sum_e += other.sum_e;
        self.n += other.n;
    }

    /// Samples in the fit.
    pub fn count(&self) -> u64 {
        self.n
    }

    /// The mean measured specific force (m/s², sensor axes), `None` without samples.
    pub fn mean_measured(&self) -> Option<Vector<Body>> {
        (self.n > 0).then(|| Vector::from_nalgebra(self.sum_f / self.n as f64))
    }

    /// The mean expected specific force (m/s², sensor axes), `None` without samples.
    pub fn mean_expected(&self) -> Option<Vector<Body>> {
        (self.n > 0).then(|| Vector::from_nalgebra(self.sum_e / self.n as f64))
    }

    /// The angle between the mean measured and the mean expected specific force (rad): the
    /// disagreement of the nominal mounting's tilt. `None` without samples or with a zero mean.
    pub fn mean_angle_rad(&self) -> Option<f64> {
        let (f, e) = (self.sum_f.norm(), self.sum_e.norm());
        (self.n > 0 && f > 0.0 && e > 0.0)
            .then(|| acos((self.sum_f.dot(&self.sum_e) / (f * e)).clamp(-1.0, 1.0)))
    }

    /// The least-squares rotation (Wahba's problem by SVD, theory §13.1) with its white-noise
    /// 1-sigma; `None` without samples.
    pub fn rotation(&self) -> Option<RotationFit> {
        if self.n == 0 {
            return None;
        }
        let tie = TIE_WEIGHT * self.b.trace().abs().max(self.e2);
        let r = wahba(&(self.b + Matrix3::identity() * tie))?;
        let cost = (self.ff + self.e2 - 2.0 * (r.transpose() * self.b).trace()).max(0.0);
        let dof = (3 * self.n).saturating_sub(3).max(1) as f64;
        let variance = cost / dof;
        // Information of a small rotation δ of R e (per unit variance): Σ (|e|² I − e eᵀ).
        let info = Matrix3::identity() * self.e2 - self.ee;
        let sigma_rad = core::array::from_fn(|k| {
            let i = info[(k, k)];
            if i > 0.0 {
                sqrt(variance / i)
            } else {
                f64::INFINITY
            }
        });
        Some(RotationFit {
            rotation: Rotation::from_matrix_unchecked(r),
            sigma_rad,
            residual_rms_mps2: sqrt(variance),
        })
    }

    /// The part of the fitted rotation about the mean expected specific force (the vertical, on
    /// the whole): its angle (rad, in (−π, π]) and white-noise 1-sigma (rad; infinite when the
    /// specific force never leaves that direction). The twist of the swing–twist decomposition
    /// of `R` about that axis.
    pub fn heading_rad(&self) -> Option<(f64, f64)> {
        let fit = self.rotation()?;
        let u = self.sum_e.try_normalize(0.0)?;
        let [w, x, y, z] = fit.rotation.quaternion_wxyz();
        let twist = 2.0 * atan2(Vector3::new(x, y, z).dot(&u), w);
        let twist = if twist > core::f64::consts::PI {
            twist - 2.0 * core::f64::consts::PI
        } else if twist <= -core::f64::consts::PI {
            twist + 2.0 * core::f64::consts::PI
        } else {
            twist
        };
        let info = u.dot(&((Matrix3::identity() * self.e2 - self.ee) * u));
        let sigma = if info > 0.0 {
            fit.residual_rms_mps2 / sqrt(info)
        } else {
            f64::INFINITY
        };
        Some((twist, sigma))
    }

    /// The axis-aligned rotation (one of [`axis_aligned_rotations`]) nearest the fitted one
    /// (the smallest rotation between them); the identity without samples.
    pub fn nearest_axis_aligned(&self) -> Rotation<Body, Body> {
        let fitted = self
            .rotation()
            .map_or_else(Matrix3::identity, |r| *r.rotation.matrix());
        let closeness = |m: &Matrix3<f64>| (m.transpose() * fitted).trace();
        let best = axis_aligned_rotations()
            .into_iter()
            .fold(Matrix3::identity(), |best, m| {
                if closeness(&m) > closeness(&best) {
                    m
                } else {
                    best
                }
            });
        Rotation::from_matrix_unchecked(best)
    }
}

/// The rotation `R` maximising `tr(Rᵀ B)` (Markley's SVD solution of Wahba's problem).
fn wahba(b: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let svd = b.svd(true, true);
    let (u, v_t) = (svd.u?, svd.v_t?);
    let d = (u.determinant() * v_t.determinant()).signum();
    let r = u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * v_t;
    r.iter().all(|x| x.is_finite()).then_some(r)
}

/// The 24 rotations that map the axes onto signed axes (the proper signed permutation
/// matrices), the identity first.
pub fn axis_aligned_rotations() -> [Matrix3<f64>; 24] {
    let mut out = [Matrix3::identity(); 24];
    let mut k = 0;
    let perms = [
        [0, 1, 2],
        [1, 2, 0],
        [2, 0, 1],
        [0, 2, 1],
        [2, 1, 0],
        [1, 0, 2],
    ];
    for (p, perm) in perms.iter().enumerate() {
        let parity = if p < 3 { 1.0 } else { -1.0 };
        for signs in 0..8u8 {
            let s = |bit: u8| if signs & (1 << bit) == 0 { 1.0 } else { -1.0 };
            let (s0, s1, s2) = (s(0), s(1), s(2));
            if s0 * s1 * s2 * parity < 0.0 {
                continue;
            }
            let mut m = Matrix3::zeros();
            m[(0, perm[0])] = s0;
            m[(1, perm[1])] = s1;
            m[(2, perm[2])] = s2;
            out[k] = m;
            k += 1;
        }
    }
    out
}
