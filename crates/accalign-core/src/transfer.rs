//! Moving-base ("transfer") alignment against a reference attitude (theory §12): the gyros
//! integrated against the reference attitude observe the mounting angles that specific force
//! misses, jointly with the accelerometer states of [`crate::alignment`], the gyro bias, the time
//! offset of the IMU stamps and the lever arm.
//!
//! Model (theory §12.1, first order in the small states, sensor axes ≈ body axes `b` after the
//! nominal mounting):
//!
//! ```text
//! ω_meas = (I + [μ×]) ω_ib^b + b_g
//! f_meas = (I + [μ×] + diag(s)) (f^b + L r) + b_a,   L = [ω̇×] + [ω×][ω×]
//! ```
//!
//! Attitude matching (theory §12.2): on windows of a few seconds the gyro is integrated from the
//! reference and the current estimate, `Ĉ(t0) = C_b^n(t0) exp(−[μ̂×])`,
//! `Ĉ̇ = Ĉ [(ω_meas − b̂_g)×] − [ω_in^n×] Ĉ`, and the attitude difference
//! `z = rotvec(Ĉ(t) exp([μ̂×]) C_n^b(t))` is linear in the states, with terms of second order in
//! `μ − μ̂` and `b_g − b̂_g` left:
//!
//! ```text
//! z + [C_b^n(t0) − C_b^n(t)] μ̂ + (∫C_b^n dt) b̂_g
//!   = [C_b^n(t0) − C_b^n(t)] μ + (∫_{t0}^{t} C_b^n dt) b_g + (w(t0) − w(t)) δτ
//! ```
//!
//! with `w = ω_nb^n` the body's rate in NED and `δτ` the time offset left after the stamps were
//! corrected (the IMU's stamps late by τ: `t_IMU = t_true + τ`, theory §12.3).
//!
//! [`TransferAccumulator`] sums the normal equations of both kinds of rows in constant memory
//! (sparse rank-one updates, no allocation); [`TransferAccumulator::solve`] weights the two
//! groups by their residual variances and solves for the 16 states of [`JointState`].

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use crate::alignment::{StateSelection, jacobian_row};
use crate::frames::{Body, Ned, Rotation, Vector};
use crate::lsq::Restricted;
use crate::math::{atan2, sqrt};

/// Number of joint states: accelerometer bias (3), misalignment μ (3), scale factors (3), gyro
/// bias (3), lever arm (3), time offset (1).
pub const JOINT_STATES: usize = 16;

/// The joint state vector (theory §12.1).
pub type JointVector = SVector<f64, JOINT_STATES>;
/// The vectors of the joint states, for a solve that does not depend on the triad's axes:
/// accelerometer bias, misalignment, each scale factor alone, gyro bias, lever arm, time offset.
const JOINT_GROUPS: [usize; JOINT_STATES] = [0, 0, 0, 1, 1, 1, 2, 3, 4, 5, 5, 5, 6, 6, 6, 7];

/// A matrix over the joint states.
pub type JointMatrix = SMatrix<f64, JOINT_STATES, JOINT_STATES>;

/// Index of the first state of each group in the joint vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointState {
    /// Accelerometer bias b_a (m/s²), indices 0–2.
    AccelBias = 0,
    /// Misalignment μ (rad), indices 3–5.
    Misalignment = 3,
    /// Accelerometer scale-factor errors s, indices 6–8.
    ScaleFactor = 6,
    /// Gyro bias b_g (rad/s), indices 9–11.
    GyroBias = 9,
    /// Lever arm r (m, body axes), indices 12–14.
    LeverArm = 12,
    /// Time offset δτ (s), index 15.
    TimeOffset = 15,
}

impl JointState {
    /// The index of axis `axis` (0–2) of this group (the time offset has one).
    pub fn index(self, axis: usize) -> usize {
        self as usize + axis
    }
}

/// Which joint states are estimated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TransferSelection {
    /// The accelerometer states (bias, misalignment, scale factors).
    pub accel: StateSelection,
    /// Estimate the gyro bias.
    pub gyro_bias: bool,
    /// Estimate the lever arm (else it is held at the value given).
    pub lever_arm: bool,
    /// Refine the time offset.
    pub time_offset: bool,
}

impl TransferSelection {
    /// Whether each joint state is estimated.
    pub fn mask(&self) -> [bool; JOINT_STATES] {
        let accel = self.accel.mask();
        core::array::from_fn(|i| match i {
            0..9 => accel[i],
            9..12 => self.gyro_bias,
            12..15 => self.lever_arm,
            _ => self.time_offset,
        })
    }
}

/// `exp([v×])`: the rotation matrix of the rotation vector `v` (rad), Rodrigues' formula with
/// a series near zero.
pub fn rotation_from_vector(v: &Vector3<f64>) -> Matrix3<f64> {
    let t2 = v.norm_squared();
    let (a, b) = if t2 < 1e-8 {
        (1.0 - t2 / 6.0, 0.5 - t2 / 24.0)
    } else {
        let t = sqrt(t2);
        (crate::math::sin(t) / t, (1.0 - crate::math::cos(t)) / t2)
    };
    let k = v.cross_matrix();
    Matrix3::identity() + k * a + k * k * b
}

/// The rotation vector (rad) of a rotation matrix `m`, accurate for small angles (from the
/// skew part and `atan2`), for angles below π.
pub fn vector_from_rotation(m: &Matrix3<f64>) -> Vector3<f64> {
    let s = Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    ) * 0.5;
    let sin = s.norm();
    let cos = 0.5 * (m.trace() - 1.0);
    let angle = atan2(sin, cos);
    if sin < 1e-12 { s } else { s * (angle / sin) }
}

/// The rotation-vector increment (rad) over one step of `dt_s` from the angular rates at its
/// start and end (rad/s): trapezoidal angle plus the two-sample coning term
/// `(dt²/12) ω_{k−1} × ω_k` (theory §12.1).
pub fn rate_increment(w_prev: &Vector<Body>, w: &Vector<Body>, dt_s: f64) -> Vector<Body> {
    (*w_prev + *w) * (0.5 * dt_s) + w_prev.cross(w) * (dt_s * dt_s / 12.0)
}

/// The rotation-vector increment (rad) of an angle increment `Δθ_k` with the two-sample coning
/// correction `Δθ_k + (1/12) Δθ_{k−1} × Δθ_k` (theory §12.1, Savage 1998).
pub fn coning_increment(previous: &Vector<Body>, current: &Vector<Body>) -> Vector<Body> {
    *current + previous.cross(current) * (1.0 / 12.0)
}

/// The lever-arm matrix `L = [ω̇×] + [ω×][ω×]` (1/s²): `L r` is the specific force of a point
/// `r` (m, body axes) from the reference point, ω = ω_ib^b (rad/s), ω̇ its rate (rad/s²)
/// (theory §12.4).
pub fn lever_arm_matrix(w: &Vector<Body>, w_dot: &Vector<Body>) -> Matrix3<f64> {
    let k = w.as_nalgebra().cross_matrix();
    w_dot.as_nalgebra().cross_matrix() + k * k
}

/// One IMU step for attitude matching.
#[derive(Clone, Copy, Debug)]
pub struct AttitudeStep {
    /// Step length (s).
    pub dt_s: f64,
    /// Rotation-vector increment of the step, gyro bias not removed (rad, sensor axes): from
    /// [`rate_increment`] or [`coning_increment`].
    pub increment_rad: Vector<Body>,
    /// Measured angular rate at the step's end (rad/s, sensor axes).
    pub rate_radps: Vector<Body>,
    /// `ω_in^n = Ω_ie^n + ω_en^n` at the step (rad/s).
    pub omega_in_radps: Vector<Ned>,
    /// Reference attitude `C_b^n` at the step's end (after the nominal mounting).
    pub reference: Rotation<Body, Ned>,
}

/// One attitude-matching row triple: the change of the corrected difference `z` (rad, NED)
/// since the previous epoch of its window, and its Jacobian. Increments of `z` carry independent
/// increments of the gyro's angle random walk, so rows of equal epochs weigh equally (the
/// least squares of a random walk, theory §12.2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeRow {
    /// Change of `z + [C_b^n(t0) − C_b^n(t)] μ̂ + (∫C dt) b̂_g` (rad, NED).
    pub z: Vector3<f64>,
    /// Its derivative by μ, the change of `C_b^n(t0) − C_b^n(t)`.
    pub d_misalignment: Matrix3<f64>,
    /// Its derivative by b_g, the change of `∫ C_b^n dt` (s).
    pub d_gyro_bias: Matrix3<f64>,
    /// Its derivative by δτ, the change of `w(t0) − w(t)` (rad/s).
    pub d_time_offset: Vector3<f64>,
}

impl AttitudeRow {
    const ZERO: Self = Self {
        z: Vector3::new(0.0, 0.0, 0.0),
        d_misalignment: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        d_gyro_bias: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        d_time_offset: Vector3::new(0.0, 0.0, 0.0),
    };

    fn minus(&self, o: &Self) -> Self {
        Self {
            z: self.z - o.z,
            d_misalignment: self.d_misalignment - o.d_misalignment,
            d_gyro_bias: self.d_gyro_bias - o.d_gyro_bias,
            d_time_offset: self.d_time_offset - o.d_time_offset,
        }
    }
}

/// What one step gave.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MatchOutcome {
    /// A new window started at this step (no row).
    Started,
    /// Integrating towards the next epoch (no row).
    Integrating,
    /// A row; `window_end` when the window closed with it.
    Row {
        /// The row.
        row: AttitudeRow,
        /// The window ended with this row (the next step starts a new one).
        window_end: bool,
    },
    /// The integrated attitude differed from the reference by more than the limit (rad): the
    /// window was dropped and a new one started here.
    Mismatch(f64),
}

/// The current estimate removed before integration, so that each row is linearised about it
/// (its rows stay in terms of the absolute states). Held fixed over a window.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Feedback {
    /// Gyro bias `b̂_g` (rad/s, sensor axes).
    pub gyro_bias: Vector3<f64>,
    /// Misalignment `μ̂` (rad).
    pub misalignment: Vector3<f64>,
}

#[derive(Clone, Copy, Debug)]
struct Window {
    feedback: Feedback,
    /// `exp([μ̂×])`.
    e_hat: Matrix3<f64>,
    c_hat: Matrix3<f64>,
    c0: Matrix3<f64>,
    w0: Vector3<f64>,
    previous: Matrix3<f64>,
    integral: Matrix3<f64>,
    elapsed_s: f64,
    /// The cumulative row at the last epoch (zero at the start).
    last: AttitudeRow,
    last_epoch_s: f64,
}

/// Integrates the gyro against the reference on consecutive windows (theory §12.2). Constant
/// memory, no allocation.
#[derive(Clone, Copy, Debug)]
pub struct AttitudeMatcher {
    window_s: f64,
    epoch_s: f64,
    max_mismatch_rad: f64,
    window: Option<Window>,
}

impl AttitudeMatcher {
    /// Windows of `window_s` seconds with a row every `epoch_s` seconds; a difference beyond
    /// `max_mismatch_rad` restarts.
    pub fn new(window_s: f64, epoch_s: f64, max_mismatch_rad: f64) -> Self {
        Self {
            window_s,
            epoch_s,
            max_mismatch_rad,
            window: None,
        }
    }

    /// Starts the next window at the next step (after a gap in the data).
    pub fn restart(&mut self) {
        self.window = None;
    }

    /// One step; a window that starts here takes `feedback` (theory §12.2): it starts from
    /// `Ĉ(t0) = C_b^n(t0) exp(−[μ̂×])` and integrates `ω_meas − b̂_g`.
    pub fn push(&mut self, step: &AttitudeStep, feedback: &Feedback) -> MatchOutcome {
        let c = *step.reference.matrix();
        let Some(win) = &mut self.window else {
            let e_hat = rotation_from_vector(&feedback.misalignment);
            self.window = Some(Window {
                feedback: *feedback,
                e_hat,
                c_hat: c * e_hat.transpose(),
                c0: c,
                w0: body_rate_ned(step, &c, &e_hat, &feedback.gyro_bias),
                previous: c,
                integral: Matrix3::zeros(),
                elapsed_s: 0.0,
                last: AttitudeRow::ZERO,
                last_epoch_s: 0.0,
            });
            return MatchOutcome::Started;
        };
        let fb = win.feedback;
        let body = step.increment_rad.as_nalgebra() - fb.gyro_bias * step.dt_s;
        let nav = step.omega_in_radps.as_nalgebra() * -step.dt_s;
        win.c_hat = rotation_from_vector(&nav) * win.c_hat * rotation_from_vector(&body);
        win.integral += (win.previous + c) * (0.5 * step.dt_s);
        win.previous = c;
        win.elapsed_s += step.dt_s;
        let z = vector_from_rotation(&(win.c_hat * win.e_hat * c.transpose()));
        let angle = z.norm();
        if angle > self.max_mismatch_rad || angle.is_nan() {
            self.window = None;
            self.push(step, feedback);
            return MatchOutcome::Mismatch(angle);
        }
        let window_end = win.elapsed_s >= self.window_s;
        if !window_end && win.elapsed_s - win.last_epoch_s < self.epoch_s {
            return MatchOutcome::Integrating;
        }
        let d_misalignment = win.c0 - c;
        let cumulative = AttitudeRow {
            z: z + d_misalignment * fb.misalignment + win.integral * fb.gyro_bias,
            d_misalignment,
            d_gyro_bias: win.integral,
            d_time_offset: win.w0 - body_rate_ned(step, &c, &win.e_hat, &fb.gyro_bias),
        };
        let row = cumulative.minus(&win.last);
        win.last = cumulative;
        win.last_epoch_s = win.elapsed_s;
        if window_end {
            self.window = None;
            self.push(step, feedback);
        }
        MatchOutcome::Row { row, window_end }
    }
}

/// `w = ω_nb^n = C_b^n exp(−[μ̂×]) (ω_meas − b̂_g) − ω_in^n` (rad/s).
fn body_rate_ned(
    step: &AttitudeStep,
    c: &Matrix3<f64>,
    e_hat: &Matrix3<f64>,
    gyro_bias: &Vector3<f64>,
) -> Vector3<f64> {
    c * e_hat.tr_mul(&(step.rate_radps.as_nalgebra() - gyro_bias))
        - step.omega_in_radps.as_nalgebra()
}

/// The sparse rows of one specific-force sample (theory §12.1, second line, and §12.3): per
/// axis the joint-state indices and Jacobian values, and the residual `y = f_meas − f_true − L r₀`.
/// A reading stamped late by δτ is the specific force of `t − δτ`: `∂y/∂δτ = −ḟ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccelRows {
    /// Residual per axis (m/s²).
    pub y: [f64; 3],
    /// Joint-state indices of the non-zero Jacobian entries, per axis.
    pub index: [[usize; 9]; 3],
    /// Jacobian values, per axis.
    pub value: [[f64; 9]; 3],
}

impl AccelRows {
    /// The rows of `y = f_meas − f_true` (m/s²), the expected specific force `f_true`, its
    /// rate `f_dot` (m/s³) and the lever-arm matrix `l` ([`lever_arm_matrix`]) at a lever arm
    /// `r0` (m) held fixed.
    pub fn new(
        y: &Vector<Body>,
        f_true: &Vector<Body>,
        f_dot: &Vector<Body>,
        l: &Matrix3<f64>,
        r0: &Vector3<f64>,
    ) -> Self {
        let y = y.as_nalgebra() - l * r0;
        let mut rows = Self {
            y: [y.x, y.y, y.z],
            index: [[0; 9]; 3],
            value: [[0.0; 9]; 3],
        };
        for axis in 0..3 {
            let j = jacobian_row(axis, f_true.as_nalgebra());
            let la = JointState::LeverArm as usize;
            let tau = JointState::TimeOffset as usize;
            rows.index[axis] = [axis, 3, 4, 5, 6 + axis, la, la + 1, la + 2, tau];
            rows.value[axis] = [
                1.0,
                j[3],
                j[4],
                j[5],
                j[6 + axis],
                l[(axis, 0)],
                l[(axis, 1)],
                l[(axis, 2)],
                -f_dot.as_nalgebra()[axis],
            ];
        }
        rows
    }
}

const ATTITUDE_INDEX: [usize; 7] = [3, 4, 5, 9, 10, 11, 15];

impl AttitudeRow {
    /// The Jacobian values of NED component `k` at [`ATTITUDE_INDEX`].
    fn values(&self, k: usize) -> [f64; 7] {
        let (m, g) = (&self.d_misalignment, &self.d_gyro_bias);
        [
            m[(k, 0)],
            m[(k, 1)],
            m[(k, 2)],
            g[(k, 0)],
            g[(k, 1)],
            g[(k, 2)],
            self.d_time_offset[k],
        ]
    }
}

/// Summed normal equations of one group of rows.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Group {
    info: JointMatrix,
    rhs: JointVector,
    yy: f64,
    rows: u64,
}

impl Default for Group {
    fn default() -> Self {
        Self {
            info: JointMatrix::zeros(),
            rhs: JointVector::zeros(),
            yy: 0.0,
            rows: 0,
        }
    }
}

impl Group {
    fn push(&mut self, index: &[usize], value: &[f64], y: f64) {
        for (&i, &vi) in index.iter().zip(value) {
            for (&j, &vj) in index.iter().zip(value) {
                self.info[(i, j)] += vi * vj;
            }
            self.rhs[i] += vi * y;
        }
        self.yy += y * y;
        self.rows += 1;
    }

    /// Residual sum of squares at `x`.
    fn rss(&self, x: &JointVector) -> f64 {
        (self.yy - 2.0 * x.dot(&self.rhs) + (x.transpose() * self.info * x)[0]).max(0.0)
    }
}

/// The joint normal equations of specific-force and attitude rows (constant memory).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TransferAccumulator {
    accel: Group,
    attitude: Group,
}

/// The solved joint estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TransferSolution {
    /// The states (units of [`JointState`]); zero for states not estimated or not observable.
    pub x: JointVector,
    /// 1-sigma from the weighted information (white residuals); NaN where not estimated.
    pub sigma: [f64; JOINT_STATES],
    /// Observable per state from both groups together.
    pub observable: [bool; JOINT_STATES],
    /// The inverse weighted information of the observable states (for the sandwich).
    pub covariance_unit: SMatrix<f64, JOINT_STATES, JOINT_STATES>,
    /// RMS residual of the specific-force rows (m/s²) and of the attitude rows (rad).
    pub residual_rms: (f64, f64),
    /// Row weights `1/σ²` of the two groups.
    pub weights: (f64, f64),
}

impl TransferSolution {
    /// The residual of one specific-force row under this solution (m/s²).
    pub fn accel_residual(&self, rows: &AccelRows, axis: usize) -> f64 {
        let model: f64 = rows.index[axis]
            .iter()
            .zip(&rows.value[axis])
            .map(|(&i, v)| self.x[i] * v)
            .sum();
        rows.y[axis] - model
    }

    /// The residual of NED component `k` of one attitude row under this solution (rad).
    pub fn attitude_residual(&self, row: &AttitudeRow, k: usize) -> f64 {
        let model: f64 = ATTITUDE_INDEX
            .iter()
            .zip(row.values(k))
            .map(|(&i, v)| self.x[i] * v)
            .sum();
        row.z[k] - model
    }
}

impl TransferAccumulator {
    /// Adds the three rows of one specific-force sample (non-finite ones are ignored).
    pub fn push_accel(&mut self, rows: &AccelRows) -> bool {
        let finite = rows
            .y
            .iter()
            .chain(rows.value.iter().flatten())
            .all(|v| v.is_finite());
        if finite {
            for a in 0..3 {
                self.accel.push(&rows.index[a], &rows.value[a], rows.y[a]);
            }
        }
        finite
    }

    /// Adds the three rows of one attitude difference (non-finite ones are ignored).
    pub fn push_attitude(&mut self, row: &AttitudeRow) -> bool {
        let values = [row.values(0), row.values(1), row.values(2)];
        let finite = row
            .z
            .iter()
            .chain(values.iter().flatten())
            .all(|v| v.is_finite());
        if finite {
            for (k, v) in values.iter().enumerate() {
                self.attitude.push(&ATTITUDE_INDEX, v, row.z[k]);
            }
        }
        finite
    }

    /// Adds the sums of another accumulator (e.g. of one batch).
    pub fn merge(&mut self, other: &Self) {
        for (g, o) in [
            (&mut self.accel, &other.accel),
            (&mut self.attitude, &other.attitude),
        ] {
            g.info += o.info;
            g.rhs += o.rhs;
            g.yy += o.yy;
            g.rows += o.rows;
        }
    }

    /// The weighted score `Σ Jᵀ w r` of these rows at `sol`: `w_a (g_a − H_a x) + w_g (g_g −
    /// H_g x)`, for the batch sandwich ([`crate::lsq::Sandwich`]) with the final estimate.
    pub fn score(&self, sol: &TransferSolution) -> JointVector {
        let (wa, wg) = sol.weights;
        (self.accel.rhs - self.accel.info * sol.x) * wa
            + (self.attitude.rhs - self.attitude.info * sol.x) * wg
    }

    /// Number of specific-force samples and attitude rows summed.
    pub fn counts(&self) -> (u64, u64) {
        (self.accel.rows / 3, self.attitude.rows / 3)
    }

    /// The least-squares solution of the selected states, each group weighted by the inverse
    /// of its residual variance (three reweighting passes from the raw variances).
    pub fn solve(&self, sel: &TransferSelection) -> TransferSolution {
        let mask = sel.mask();
        let var = |g: &Group, x: &JointVector| {
            if g.rows == 0 {
                1.0
            } else {
                (g.rss(x) / g.rows as f64).max(1e-30)
            }
        };
        let mut x = JointVector::zeros();
        let mut weights = (1.0 / var(&self.accel, &x), 1.0 / var(&self.attitude, &x));
        let mut solution = self.solve_weighted(&mask, weights);
        for _ in 0..3 {
            x = solution.x;
            weights = (1.0 / var(&self.accel, &x), 1.0 / var(&self.attitude, &x));
            solution = self.solve_weighted(&mask, weights);
        }
        solution
    }

    /// The weighted normal equations of the states in `mask`, restricted to what they
    /// determine (whitened per vector of states: the same in any axes of the triad).
    fn weighted(&self, mask: &[bool; JOINT_STATES], w: (f64, f64)) -> Restricted<JOINT_STATES> {
        let h = self.accel.info * w.0 + self.attitude.info * w.1;
        let g = self.accel.rhs * w.0 + self.attitude.rhs * w.1;
        Restricted::new(&h, &g, mask, &JOINT_GROUPS)
    }

    fn solve_weighted(&self, mask: &[bool; JOINT_STATES], w: (f64, f64)) -> TransferSolution {
        let r = self.weighted(mask, w);
        self.solution(r.x, r.p, r.observable, w)
    }

    /// Observable per state (among `sel`) from the specific-force rows alone and from the
    /// attitude rows alone: what each kind of row determines, for the report (theory §12.5).
    pub fn observable_alone(
        &self,
        sel: &TransferSelection,
    ) -> ([bool; JOINT_STATES], [bool; JOINT_STATES]) {
        let mask = sel.mask();
        let alone = |info: &JointMatrix| {
            Restricted::new(info, &JointVector::zeros(), &mask, &JOINT_GROUPS).observable
        };
        (alone(&self.accel.info), alone(&self.attitude.info))
    }

    fn solution(
        &self,
        x: JointVector,
        p: JointMatrix,
        observable: [bool; JOINT_STATES],
        w: (f64, f64),
    ) -> TransferSolution {
        let sigma = core::array::from_fn(|i| {
            if observable[i] {
                sqrt(p[(i, i)].max(0.0))
            } else {
                f64::NAN
            }
        });
        let rms = |g: &Group| {
            if g.rows == 0 {
                f64::NAN
            } else {
                sqrt(g.rss(&x) / g.rows as f64)
            }
        };
        TransferSolution {
            x,
            sigma,
            observable,
            covariance_unit: p,
            residual_rms: (rms(&self.accel), rms(&self.attitude)),
            weights: w,
        }
    }
}

/// One grid cell of a [`LagCorrelator`] series: the sum and count of its values, and their
/// mean as of the last time the cell was closed (NaN before, or without values).
#[derive(Clone, Copy, Debug)]
struct Cell {
    cell: i64,
    sum: f64,
    n: u32,
    mean: f64,
}

impl Cell {
    const EMPTY: Self = Self::new(i64::MIN);

    const fn new(cell: i64) -> Self {
        Self {
            cell,
            sum: 0.0,
            n: 0,
            mean: f64::NAN,
        }
    }

    /// Takes the mean of what the cell holds (NaN when it holds nothing).
    fn close(&mut self) {
        if self.n > 0 {
            self.mean = self.sum / f64::from(self.n);
        }
    }
}

/// Coarse time offset by cross-correlation of two rate magnitudes on a common grid (theory
/// §12.3): series `a` the IMU's `|ω_meas|`, series `b` the reference's `|ω_nb|`, both averaged
/// per grid cell. A ring of `CELLS` cells per series (at least `4 · lags + 2`, lags the number
/// of grid cells in the search range on either side); constant memory.
#[derive(Clone, Debug)]
pub struct LagCorrelator<const CELLS: usize> {
    cell_s: f64,
    lags: i64,
    series: [[Cell; CELLS]; 2],
    newest: [i64; 2],
    done_through: i64,
    /// Per lag: Σab, Σa, Σb, Σa², Σb², n.
    sums: [[f64; 6]; CELLS],
}

impl<const CELLS: usize> LagCorrelator<CELLS> {
    /// A correlator of cells `cell_s` seconds long over lags of at most `max_lag_s`; `None`
    /// unless both are positive and the ring holds the range.
    pub fn new(cell_s: f64, max_lag_s: f64) -> Option<Self> {
        let lags = crate::math::ceil(max_lag_s / cell_s);
        (cell_s > 0.0 && lags >= 1.0 && 4.0 * lags + 2.0 <= CELLS as f64).then_some(Self {
            cell_s,
            lags: lags as i64,
            series: [[Cell::EMPTY; CELLS]; 2],
            newest: [i64::MIN; 2],
            done_through: i64::MIN,
            sums: [[0.0; 6]; CELLS],
        })
    }

    fn slot(cell: i64) -> usize {
        cell.rem_euclid(CELLS as i64) as usize
    }

    /// The mean of `cell` of `series`, when the ring still holds it and it has values (the
    /// cell must have been closed since its last value).
    fn value(&self, series: usize, cell: i64) -> Option<f64> {
        let c = &self.series[series][Self::slot(cell)];
        (c.cell == cell && c.n > 0).then_some(c.mean)
    }

    /// Closes the newest cell of each series, so that [`Self::value`] sees all of it.
    fn close_newest(&mut self) {
        for (series, &newest) in self.series.iter_mut().zip(&self.newest) {
            let c = &mut series[Self::slot(newest)];
            if c.cell == newest {
                c.close();
            }
        }
    }

    /// Adds a value of series `a` (`series` 0) or `b` (1) at time `t_s` (s); values older than
    /// the newest cell of their series are dropped.
    pub fn push(&mut self, series: usize, t_s: f64, value: f64) {
        let cell_f = crate::math::floor(t_s / self.cell_s);
        if !(value.is_finite() && cell_f.abs() < 1e15) {
            return;
        }
        let cell = cell_f as i64;
        if cell < self.newest[series] {
            return;
        }
        if cell > self.newest[series] {
            let previous = &mut self.series[series][Self::slot(self.newest[series])];
            if previous.cell == self.newest[series] {
                previous.close();
            }
            self.newest[series] = cell;
            self.series[series][Self::slot(cell)] = Cell::new(cell);
            let complete = self.newest[0].min(self.newest[1]).saturating_sub(1);
            self.finish_through(complete.saturating_sub(self.lags));
        }
        let c = &mut self.series[series][Self::slot(cell)];
        c.sum += value;
        c.n += 1;
    }

    /// Correlates every cell `k ≤ last` of `a` (not yet done) with its lagged partners in `b`
    /// (every cell it reads is closed: `last` lies `lags` cells before the newest of both).
    fn finish_through(&mut self, last: i64) {
        let start = self
            .done_through
            .saturating_add(1)
            .max(last.saturating_sub(CELLS as i64));
        let n_lags = (2 * self.lags + 1) as usize;
        for k in start..=last {
            let Some(a) = self.value(0, k) else {
                continue;
            };
            let newest_partner = k + self.lags;
            for (l, s) in (0i64..).zip(&mut self.sums[..n_lags]) {
                let partner = newest_partner - l;
                let c = &self.series[1][Self::slot(partner)];
                if c.cell == partner && c.n > 0 {
                    let b = c.mean;
                    for (acc, v) in s.iter_mut().zip([a * b, a, b, a * a, b * b, 1.0]) {
                        *acc += v;
                    }
                }
            }
        }
        self.done_through = self.done_through.max(last);
    }

    /// The lag `τ` (s) at which `a(t)` best matches `b(t − τ)` (`a` late by τ), refined by a
    /// parabola through the peak of the correlation coefficient.
    pub fn best_lag(&mut self) -> LagPeak {
        self.close_newest();
        let newest = self.newest[0].min(self.newest[1]);
        self.finish_through(newest.saturating_sub(self.lags));
        let n_lags = (2 * self.lags + 1) as usize;
        let rho = |l: usize| {
            let [ab, a, b, aa, bb, n] = self.sums[l];
            let den = sqrt((aa - a * a / n) * (bb - b * b / n));
            if n > 10.0 && den > 0.0 {
                (ab - a * b / n) / den
            } else {
                f64::NAN
            }
        };
        let Some((best, peak)) = (0..n_lags)
            .map(|l| (l, rho(l)))
            .filter(|(_, r)| r.is_finite())
            .max_by(|x, y| x.1.total_cmp(&y.1))
        else {
            return LagPeak::NoPeak;
        };
        let lag = |l: f64| (l - self.lags as f64) * self.cell_s;
        if best == 0 || best + 1 == n_lags {
            return LagPeak::AtEdge(lag(best as f64));
        }
        let (r0, r2) = (rho(best - 1), rho(best + 1));
        let den = r0 - 2.0 * peak + r2;
        let shift = if den < 0.0 {
            0.5 * (r0 - r2) / den
        } else {
            0.0
        };
        LagPeak::Found {
            lag_s: lag(best as f64 + shift),
            correlation: peak,
        }
    }
}

/// What [`LagCorrelator::best_lag`] found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LagPeak {
    /// A peak inside the range: the lag (s) and the correlation coefficient there.
    Found {
        /// Lag (s).
        lag_s: f64,
        /// Correlation coefficient at the peak.
        correlation: f64,
    },
    /// The best correlation lies at the edge of the range (lag in s): the true one may be
    /// beyond it.
    AtEdge(f64),
    /// Not enough overlapping data.
    NoPeak,
}

#[cfg(feature = "std")]
mod bounded {
    use super::*;
    use crate::solve::{BoundedSolution, SolveError, bounded_least_squares};
    use nalgebra::{DMatrix, DVector};

    impl TransferAccumulator {
        /// [`Self::solve`] within `|x_i| ≤ limit[i]` (infinite for no bound), solved as a QP
        /// with clarabel at the weights of the unbounded solution; with the bounds that are
        /// active per state.
        pub fn solve_bounded(
            &self,
            sel: &TransferSelection,
            limit: &[f64; JOINT_STATES],
        ) -> Result<(TransferSolution, [Option<bool>; JOINT_STATES]), SolveError> {
            let mask = sel.mask();
            let free = self.solve(sel);
            let r = self.weighted(&mask, free.weights);
            let hi: Vec<f64> = (0..JOINT_STATES)
                .map(|i| if mask[i] { limit[i] } else { 0.0 })
                .collect();
            let lo: Vec<f64> = hi.iter().map(|v| -v).collect();
            let hd = DMatrix::from_fn(JOINT_STATES, JOINT_STATES, |i, j| r.h[(i, j)]);
            let gd = DVector::from_column_slice(r.g.as_slice());
            let BoundedSolution { x, active } = bounded_least_squares(&hd, &gd, &lo, &hi)?;
            let x = JointVector::from_column_slice(x.as_slice());
            let (p, observable) = (r.p, r.observable);
            let active = core::array::from_fn(|i| if observable[i] { active[i] } else { None });
            Ok((self.solution(x, p, observable, free.weights), active))
        }
    }
}
