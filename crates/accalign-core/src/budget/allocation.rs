//! Turning an allowed |δD| ≤ Δ into allowed navigation-parameter errors (theory §8).
//!
//! Given the sensitivities `s_i = ∂D/∂p_i` ([`crate::sensitivity`]), an allowed error of D
//! Δ (m/s²) is shared out as `δp_i = w_i Δ / |s_i|`:
//!
//! * [`Rule::Single`]: `w_i = 1`, each parameter alone (all other errors zero);
//! * [`Rule::EqualWorstCase`]: `w_i = 1/n`, so that `Σ |s_i| δp_i ≤ Δ`;
//! * [`Rule::EqualRss`]: `w_i = 1/√n`, so that `sqrt(Σ (s_i δp_i)²) = Δ`;
//! * [`Rule::WeightedLinear`] / [`Rule::WeightedRss`]: given weights normalised to `Σ w_i = 1`
//!   resp. `Σ w_i² = 1`.
//!
//! n counts the parameters with non-zero sensitivity; a zero sensitivity (|s_i| ≤
//! [`ZERO_SENSITIVITY`]) leaves its parameter unconstrained by D (`None`). Because the
//! sensitivities depend on the operating point, [`worst_case`] takes the largest |s_i| over a
//! grid of headings and latitudes (an [`Envelope`]). Everything is fixed-size, no allocation.

use crate::math::{abs, sqrt};
use crate::sensitivity::{PARAMETER_COUNT, PerParameter, Sensitivities};

/// A sensitivity at or below this magnitude counts as zero (m/s² per SI unit of the
/// parameter): an error of one unit of the parameter would move D by at most 1e-15 m/s²
/// (1e-10 mGal). It absorbs the rounding left in symmetric zeros such as ∂D/∂k at k = 90°.
pub const ZERO_SENSITIVITY: f64 = 1e-15;

/// How the allowed error Δ is shared among the parameters (theory §8).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rule {
    /// Single-parameter bound `δp_i = Δ/|s_i|`, all other errors zero.
    Single,
    /// Equal influence, worst-case (linear) sum: `δp_i = Δ/(n |s_i|)`.
    EqualWorstCase,
    /// Equal influence, root-sum-square (independent random errors): `δp_i = Δ/(√n |s_i|)`.
    EqualRss,
    /// `δp_i = w_i Δ/|s_i|` with the given weights (≥ 0, dimensionless) scaled to `Σ w_i = 1`
    /// over the constrained parameters; a constrained parameter of weight 0 is allowed no
    /// error at all (`Some(0.0)`).
    WeightedLinear(PerParameter<f64>),
    /// `δp_i = w_i Δ/|s_i|` with the given weights (≥ 0, dimensionless) scaled to
    /// `Σ w_i² = 1` over the constrained parameters; weight 0 means `Some(0.0)`.
    WeightedRss(PerParameter<f64>),
}

/// Why an allocation could not be made.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum AllocationError {
    /// The allowed error Δ is not a finite positive number (m/s²).
    #[error("the allowed error of D must be finite and positive")]
    InvalidDelta,
    /// A weight is negative or not finite, or the weights of all constrained parameters are 0.
    #[error("weights must be finite, non-negative and not all zero on constrained parameters")]
    InvalidWeights,
}

/// The allowed parameter errors for an allowed |δD| ≤ Δ (theory §8).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Allocation {
    /// n, the number of parameters with non-zero sensitivity.
    pub n_constrained: usize,
    /// The allowed error δp_i in the unit of each parameter (see [`PerParameter`]); `None`
    /// where the sensitivity is zero, i.e. the parameter is not constrained by this D.
    pub allowed: PerParameter<Option<f64>>,
}

/// Allowed errors δp_i (units of each parameter) keeping |δD| ≤ `delta_mps2` (m/s²) for the
/// sensitivities `s` under `rule` (theory §8 "Turning an allowed |δD| ≤ Δ into allowed
/// parameter errors").
pub fn allocate(
    delta_mps2: f64,
    s: &Sensitivities,
    rule: &Rule,
) -> Result<Allocation, AllocationError> {
    if !(delta_mps2.is_finite() && delta_mps2 > 0.0) {
        return Err(AllocationError::InvalidDelta);
    }
    let sens = s.to_array();
    let constrained = sens.map(|x| abs(x) > ZERO_SENSITIVITY);
    let weights = weights(rule, &constrained)?;
    let allowed =
        core::array::from_fn(|i| constrained[i].then(|| weights[i] * delta_mps2 / abs(sens[i])));
    Ok(Allocation {
        n_constrained: constrained.iter().filter(|&&c| c).count(),
        allowed: PerParameter::from_array(allowed),
    })
}

/// The weights w_i of a rule on the constrained parameters, normalised.
fn weights(
    rule: &Rule,
    constrained: &[bool; PARAMETER_COUNT],
) -> Result<[f64; PARAMETER_COUNT], AllocationError> {
    let ones = [1.0; PARAMETER_COUNT];
    match rule {
        Rule::Single => Ok(ones),
        Rule::EqualWorstCase => normalised(&ones, constrained, Sum::Linear),
        Rule::EqualRss => normalised(&ones, constrained, Sum::Rss),
        Rule::WeightedLinear(w) => normalised(&w.to_array(), constrained, Sum::Linear),
        Rule::WeightedRss(w) => normalised(&w.to_array(), constrained, Sum::Rss),
    }
}

/// How weights are normalised: `Σ w = 1` or `Σ w² = 1`.
#[derive(Clone, Copy)]
enum Sum {
    Linear,
    Rss,
}

/// `w` scaled so that its sum (or sum of squares) over the constrained parameters is 1.
fn normalised(
    w: &[f64; PARAMETER_COUNT],
    constrained: &[bool; PARAMETER_COUNT],
    sum: Sum,
) -> Result<[f64; PARAMETER_COUNT], AllocationError> {
    if w.iter().any(|x| !x.is_finite() || *x < 0.0) {
        return Err(AllocationError::InvalidWeights);
    }
    // No constrained parameter at all: nothing to share, every entry ends up `None`.
    if constrained.iter().all(|c| !c) {
        return Ok(*w);
    }
    let on = |i: usize| if constrained[i] { w[i] } else { 0.0 };
    let norm = match sum {
        Sum::Linear => (0..PARAMETER_COUNT).map(on).sum::<f64>(),
        Sum::Rss => sqrt((0..PARAMETER_COUNT).map(|i| on(i) * on(i)).sum::<f64>()),
    };
    if !(norm.is_finite() && norm > 0.0) {
        return Err(AllocationError::InvalidWeights);
    }
    Ok(w.map(|x| x / norm))
}

/// An evenly spaced grid `min, …, max` of `steps` points (units of the gridded quantity);
/// `steps ≤ 1` means the single point `min`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GridRange {
    /// First grid point.
    pub min: f64,
    /// Last grid point.
    pub max: f64,
    /// Number of grid points, both ends included.
    pub steps: usize,
}

impl GridRange {
    /// All headings 0 … 2π rad in `steps` points (with 361 points: every degree, both 0 and
    /// 360°).
    pub fn full_circle(steps: usize) -> Self {
        Self {
            min: 0.0,
            max: 2.0 * core::f64::consts::PI,
            steps,
        }
    }

    /// The single point `x`.
    pub fn point(x: f64) -> Self {
        Self {
            min: x,
            max: x,
            steps: 1,
        }
    }

    /// The number of points actually visited, `max(steps, 1)`.
    pub fn points(&self) -> usize {
        self.steps.max(1)
    }

    /// Grid point `i` (0-based): `min + (max − min) i/(steps − 1)`.
    pub fn value(&self, i: usize) -> f64 {
        if self.steps <= 1 {
            self.min
        } else {
            self.min + (self.max - self.min) * i as f64 / (self.steps - 1) as f64
        }
    }
}

/// A flight envelope over which sensitivities are maximised (theory §8: "at least over heading
/// 0–360° and latitude").
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Envelope {
    /// Headings (courses) k (rad), clockwise from north.
    pub course_rad: GridRange,
    /// Geodetic latitudes φ (rad).
    pub lat_rad: GridRange,
}

/// The largest |∂D/∂p| per parameter (units per [`PerParameter`]) over every grid point
/// `(lat_rad, course_rad)` of `envelope`, with `sensitivities(lat_rad, course_rad)` giving the
/// sensitivities there (theory §8). The result is non-negative; feed it to [`allocate`].
pub fn worst_case(
    envelope: &Envelope,
    mut sensitivities: impl FnMut(f64, f64) -> Sensitivities,
) -> Sensitivities {
    let mut worst = [0.0f64; PARAMETER_COUNT];
    for i in 0..envelope.lat_rad.points() {
        let lat = envelope.lat_rad.value(i);
        for j in 0..envelope.course_rad.points() {
            let s = sensitivities(lat, envelope.course_rad.value(j)).to_array();
            for (w, x) in worst.iter_mut().zip(s) {
                *w = w.max(abs(x));
            }
        }
    }
    PerParameter::from_array(worst)
}
