//! The zero-phase low-pass filters of `accalign gravity` (theory §15.3), applied to every term
//! of the profile alike so that the measurement and its corrections keep one response.
//!
//! - `gaussian:SIGMA[s][:CUT]`: the FIR kernel `w(t) ∝ exp(−t² / (2 σ²))` sampled at the
//!   profile's epochs, cut at ±CUT σ (default [`DEFAULT_GAUSSIAN_CUT`]) and normalised to a sum
//!   of one. Its response is `exp(−2 π² σ² f²)`: one half at `f = 0.1874 / σ`. Near the ends of
//!   the data the kernel is renormalised over the epochs that exist (those epochs are flagged).
//! - `butterworth:ORDER:CUTOFF[Hz]`: an ORDER-pole Butterworth low-pass designed by the
//!   bilinear transform with the cutoff pre-warped, run forward and backward (zero phase), as
//!   second-order sections. Its response is `1 / (1 + (f / f_c)^{2 ORDER})` (the square of one
//!   pass: one half at the cutoff). The ends are padded by odd reflection and each section
//!   starts in its steady state for the first value.
//!
//! Where to cut the Gaussian: the kernel's value at the cut is a step, and a step passes the
//! high-frequency noise of differentiated navigation data unfiltered. Heights with 5 cm of
//! white noise at 10 Hz, differentiated twice and filtered with σ = 120 s, leave 0.0046 mGal
//! with the whole kernel; cut at ±3σ 3.7 mGal, at ±4σ 0.11 mGal, at ±5σ 0.0048 mGal, at ±6σ
//! the whole kernel's value to 1e-6 (`tests::a_cut_at_three_sigma_passes_differentiated_height_noise`;
//! σ = 60 s: 7.4, 0.22, 0.026, 0.026 mGal). Hence the default cut of 6σ.

use std::fmt;
use std::str::FromStr;

/// Default cut of the Gaussian kernel (σ).
pub const DEFAULT_GAUSSIAN_CUT: f64 = 6.0;

/// Relative size below which the Butterworth's impulse response counts as ended.
const BUTTERWORTH_TAIL: f64 = 1e-4;

/// A zero-phase low-pass filter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Filter {
    /// Gaussian kernel of standard deviation `sigma_s` (s), cut at ±`cut` σ.
    Gaussian {
        /// σ (s).
        sigma_s: f64,
        /// Half width of the kernel (σ).
        cut: f64,
    },
    /// Butterworth, run forward and backward.
    Butterworth {
        /// Poles of one pass.
        order: u32,
        /// Cutoff of one pass, −3 dB (Hz); the zero-phase filter is −6 dB there.
        cutoff_hz: f64,
    },
}

impl Default for Filter {
    fn default() -> Self {
        Self::Gaussian {
            sigma_s: 60.0,
            cut: DEFAULT_GAUSSIAN_CUT,
        }
    }
}

impl fmt::Display for Filter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Gaussian { sigma_s, cut } => write!(f, "gaussian:{sigma_s}s:{cut}"),
            Self::Butterworth { order, cutoff_hz } => {
                write!(f, "butterworth:{order}:{cutoff_hz}Hz")
            }
        }
    }
}

fn number(text: &str, unit: &str, what: &str) -> Result<f64, String> {
    let t = text.trim();
    let t = t.strip_suffix(unit).unwrap_or(t);
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("{what} `{text}` must be a positive number")),
    }
}

impl FromStr for Filter {
    type Err = String;

    /// `gaussian:120s`, `gaussian:120s:5`, `butterworth:4:0.01Hz`.
    fn from_str(s: &str) -> Result<Self, String> {
        let parts: Vec<&str> = s.split(':').collect();
        match parts.as_slice() {
            ["gaussian", sigma] => Ok(Self::Gaussian {
                sigma_s: number(sigma, "s", "the Gaussian's sigma")?,
                cut: DEFAULT_GAUSSIAN_CUT,
            }),
            ["gaussian", sigma, cut] => Ok(Self::Gaussian {
                sigma_s: number(sigma, "s", "the Gaussian's sigma")?,
                cut: number(cut, "", "the Gaussian's cut")?,
            }),
            ["butterworth", order, cutoff] => {
                let order = order
                    .parse::<u32>()
                    .ok()
                    .filter(|n| (1..=12).contains(n))
                    .ok_or_else(|| format!("the Butterworth order `{order}` must be 1 to 12"))?;
                Ok(Self::Butterworth {
                    order,
                    cutoff_hz: number(cutoff, "Hz", "the Butterworth cutoff")?,
                })
            }
            _ => Err(format!(
                "`{s}` is not a filter: use gaussian:SIGMA (e.g. gaussian:120s, gaussian:120s:6 to set the cut in sigma) or butterworth:ORDER:CUTOFF (e.g. butterworth:4:0.01Hz)"
            )),
        }
    }
}

/// One second-order section `(b0, b1, b2, a1, a2)` with `a0 = 1` and unit gain at DC.
type Section = [f64; 5];

/// The noise integrals of a filter's impulse response `w(t)` (a density, ∫w = 1):
/// `∫w²` (1/s), `∫w′²` (1/s³) and `∫w″²` (1/s⁵).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NoiseIntegrals {
    /// `∫ w² dt` (1/s): white noise of per-sample σ at interval Δt leaves `σ² Δt ∫w²`.
    pub w2_per_s: f64,
    /// `∫ w′² dt` (1/s³): the same for a noise differentiated once.
    pub dw2_per_s3: f64,
    /// `∫ w″² dt` (1/s⁵): the same for a noise differentiated twice.
    pub ddw2_per_s5: f64,
}

impl Filter {
    /// Refuses a filter that needs more data than `duration_s` or is too fine for `rate_hz`.
    pub fn check(&self, rate_hz: f64, duration_s: f64) -> Result<(), String> {
        // A Butterworth's reach is measured on its impulse response: refuse one whose time
        // constant alone exceeds the data before building that response.
        if let Self::Butterworth { order, cutoff_hz } = *self
            && f64::from(order) / cutoff_hz > duration_s
        {
            return Err(format!(
                "the filter {self} reaches {:.0} s, longer than the data ({duration_s:.0} s): use a shorter filter",
                f64::from(order) / cutoff_hz
            ));
        }
        let span = 2.0 * self.half_span_s(rate_hz);
        if span > duration_s {
            return Err(format!(
                "the filter {self} spans {span:.0} s, longer than the data ({duration_s:.0} s): use a shorter filter"
            ));
        }
        let fine = match *self {
            Self::Gaussian { sigma_s, .. } => sigma_s * rate_hz < 2.0,
            Self::Butterworth { cutoff_hz, .. } => cutoff_hz >= 0.4 * rate_hz,
        };
        if fine {
            return Err(format!(
                "the filter {self} is too fine for profile epochs at {rate_hz} Hz: raise --rate or widen the filter"
            ));
        }
        Ok(())
    }

    /// How far the filter reaches to either side (s): the Gaussian's cut, the time after
    /// which the Butterworth's two-pass impulse response stays below 1e-4 of its peak.
    pub fn half_span_s(&self, rate_hz: f64) -> f64 {
        match *self {
            Self::Gaussian { sigma_s, cut } => sigma_s * cut,
            Self::Butterworth { .. } => {
                let h = self.impulse_response(rate_hz);
                let peak = h.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let mid = h.len() / 2;
                let last = h[mid..]
                    .iter()
                    .rposition(|v| v.abs() > BUTTERWORTH_TAIL * peak)
                    .unwrap_or(0);
                last as f64 / rate_hz
            }
        }
    }

    /// The filter applied to `x`, sampled at `rate_hz`.
    pub fn apply(&self, x: &[f64], rate_hz: f64) -> Vec<f64> {
        match *self {
            Self::Gaussian { .. } => convolve(x, &self.gaussian_kernel(rate_hz)),
            Self::Butterworth { order, cutoff_hz } => filtfilt(
                x,
                &butterworth_sections(order, cutoff_hz, rate_hz),
                self.pad(x.len(), rate_hz),
            ),
        }
    }

    fn pad(&self, n: usize, rate_hz: f64) -> usize {
        match *self {
            Self::Gaussian { .. } => 0,
            Self::Butterworth { order, cutoff_hz } => {
                let settle = 3.0 * f64::from(order) / cutoff_hz * rate_hz;
                (settle.ceil() as usize).min(n.saturating_sub(1))
            }
        }
    }

    /// The normalised Gaussian kernel at `rate_hz`, `2 ⌊cut σ rate⌋ + 1` taps.
    fn gaussian_kernel(&self, rate_hz: f64) -> Vec<f64> {
        let Self::Gaussian { sigma_s, cut } = *self else {
            return vec![1.0];
        };
        let half = (cut * sigma_s * rate_hz).floor() as i64;
        let w: Vec<f64> = (-half..=half)
            .map(|j| {
                let t = j as f64 / rate_hz;
                (-t * t / (2.0 * sigma_s * sigma_s)).exp()
            })
            .collect();
        let sum: f64 = w.iter().sum();
        w.into_iter().map(|v| v / sum).collect()
    }

    /// The filter's response to a unit impulse in the middle of a long series: the weights
    /// `h_j` of the epochs around an output epoch, away from the ends (sum one).
    pub fn impulse_response(&self, rate_hz: f64) -> Vec<f64> {
        match *self {
            Self::Gaussian { .. } => self.gaussian_kernel(rate_hz),
            Self::Butterworth { order, cutoff_hz } => {
                // Long enough for the response to die: 40 time constants of one pole.
                let half = (40.0 * f64::from(order) / cutoff_hz * rate_hz).ceil() as usize;
                let mut x = vec![0.0; 2 * half + 1];
                x[half] = 1.0;
                filtfilt(&x, &butterworth_sections(order, cutoff_hz, rate_hz), 0)
            }
        }
    }

    /// `∫w²`, `∫w′²`, `∫w″²` of the impulse response at `rate_hz` (derivatives by central
    /// differences of the sampled response).
    pub fn noise_integrals(&self, rate_hz: f64) -> NoiseIntegrals {
        let h = self.impulse_response(rate_hz);
        let at = |j: usize| h.get(j).copied().unwrap_or(0.0);
        let n = h.len();
        let (mut w2, mut dw2, mut ddw2) = (0.0, 0.0, 0.0);
        for j in 0..n + 2 {
            let (prev, this, next) = (
                j.checked_sub(2).map_or(0.0, at),
                j.checked_sub(1).map_or(0.0, at),
                at(j),
            );
            w2 += this * this;
            dw2 += (0.5 * (next - prev)).powi(2);
            ddw2 += (next - 2.0 * this + prev).powi(2);
        }
        // w(t_j) = h_j r and ∫f² dt ≈ Σ f(t_j)² / r; each derivative brings one more r.
        NoiseIntegrals {
            w2_per_s: w2 * rate_hz,
            dw2_per_s3: dw2 * rate_hz.powi(3),
            ddw2_per_s5: ddw2 * rate_hz.powi(5),
        }
    }
}

/// `x` convolved with the symmetric kernel `w` (odd length), renormalised where the kernel
/// runs past the ends.
fn convolve(x: &[f64], w: &[f64]) -> Vec<f64> {
    let half = w.len() / 2;
    let n = x.len();
    (0..n)
        .map(|i| {
            let lo = i.saturating_sub(half);
            let hi = (i + half).min(n - 1);
            let (mut sum, mut weight) = (0.0, 0.0);
            for (k, xk) in x.iter().enumerate().take(hi + 1).skip(lo) {
                let wk = w[k + half - i];
                sum += wk * xk;
                weight += wk;
            }
            sum / weight
        })
        .collect()
}

/// The second-order sections of an `order`-pole Butterworth low-pass at `cutoff_hz` for
/// samples at `rate_hz`: analog poles on the unit circle scaled by the pre-warped cutoff,
/// mapped by the bilinear transform, zeros at z = −1, each section of unit gain at DC (an odd
/// order ends with a first-order section, stored with `b2 = a2 = 0`).
fn butterworth_sections(order: u32, cutoff_hz: f64, rate_hz: f64) -> Vec<Section> {
    let k = (std::f64::consts::PI * cutoff_hz / rate_hz).tan();
    let n = f64::from(order);
    let mut sections = Vec::new();
    for i in 0..order / 2 {
        // Pole pair at angle θ from the negative real axis: s² + 2 cos θ s + 1 (normalised).
        let theta = std::f64::consts::PI * (2.0 * f64::from(i) + 1.0) / (2.0 * n);
        let c = theta.cos();
        let a0 = 1.0 + 2.0 * c * k + k * k;
        let a1 = 2.0 * (k * k - 1.0) / a0;
        let a2 = (1.0 - 2.0 * c * k + k * k) / a0;
        let g = (1.0 + a1 + a2) / 4.0;
        sections.push([g, 2.0 * g, g, a1, a2]);
    }
    if order % 2 == 1 {
        let a1 = (k - 1.0) / (k + 1.0);
        let g = (1.0 + a1) / 2.0;
        sections.push([g, g, 0.0, a1, 0.0]);
    }
    sections
}

/// One pass of the cascade over `x` (transposed direct form II), each section starting in its
/// steady state for the first value.
fn cascade(x: &mut [f64], sections: &[Section]) {
    let Some(&x0) = x.first() else {
        return;
    };
    for &[b0, b1, b2, a1, a2] in sections {
        // Steady state for a constant input x0 (unit DC gain: output x0 too).
        let mut z2 = (b2 - a2) * x0;
        let mut z1 = (b1 - a1) * x0 + z2;
        for v in x.iter_mut() {
            let input = *v;
            let y = b0 * input + z1;
            z1 = b1 * input - a1 * y + z2;
            z2 = b2 * input - a2 * y;
            *v = y;
        }
    }
}

/// Forward and backward through `sections`, `x` padded by `pad` epochs of odd reflection at
/// both ends.
fn filtfilt(x: &[f64], sections: &[Section], pad: usize) -> Vec<f64> {
    let n = x.len();
    if n == 0 {
        return Vec::new();
    }
    let mut y = Vec::with_capacity(n + 2 * pad);
    y.extend((1..=pad).rev().map(|j| 2.0 * x[0] - x[j]));
    y.extend_from_slice(x);
    y.extend((1..=pad).map(|j| 2.0 * x[n - 1] - x[n - 1 - j]));
    cascade(&mut y, sections);
    y.reverse();
    cascade(&mut y, sections);
    y.reverse();
    y[pad..pad + n].to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn sine(f_hz: f64, rate: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| (2.0 * PI * f_hz * i as f64 / rate).sin())
            .collect()
    }

    /// Amplitude of the filtered sine in the middle third.
    fn gain(filter: &Filter, f_hz: f64, rate: f64) -> f64 {
        let n = 20_000;
        let y = filter.apply(&sine(f_hz, rate, n), rate);
        y[n / 3..2 * n / 3]
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()))
    }

    #[test]
    fn parses_and_refuses() {
        assert_eq!(
            "gaussian:120s".parse::<Filter>(),
            Ok(Filter::Gaussian {
                sigma_s: 120.0,
                cut: 6.0
            })
        );
        assert_eq!(
            "butterworth:4:0.01Hz".parse::<Filter>(),
            Ok(Filter::Butterworth {
                order: 4,
                cutoff_hz: 0.01
            })
        );
        for bad in [
            "gaussian",
            "gaussian:-3s",
            "butterworth:0:1Hz",
            "box:3",
            "gaussian:nan",
        ] {
            assert!(bad.parse::<Filter>().is_err(), "{bad}");
        }
    }

    #[test]
    fn gaussian_response_is_exp_minus_two_pi_squared_sigma_squared_f_squared() {
        let g = Filter::Gaussian {
            sigma_s: 30.0,
            cut: 6.0,
        };
        for f in [0.002, 0.005, 0.01] {
            let expected = (-2.0 * PI * PI * 900.0 * f * f).exp();
            assert!((gain(&g, f, 1.0) - expected).abs() < 2e-3, "{f}");
        }
    }

    #[test]
    fn butterworth_two_pass_response_is_one_over_one_plus_f_over_fc_to_the_2n() {
        let b = Filter::Butterworth {
            order: 4,
            cutoff_hz: 0.02,
        };
        for f in [0.005, 0.02, 0.03] {
            // Bilinear warping: the analog frequency of f is tan(π f / r) / tan(π f_c / r).
            let ratio = (PI * f).tan() / (PI * 0.02).tan();
            let expected = 1.0 / (1.0 + ratio.powi(8));
            assert!(
                (gain(&b, f, 1.0) - expected).abs() < 2e-3,
                "{f}: {}",
                gain(&b, f, 1.0)
            );
        }
        // A constant passes unchanged, ends included.
        let y = b.apply(&[3.5; 500], 1.0);
        assert!(y.iter().all(|v| (v - 3.5).abs() < 1e-12));
    }

    #[test]
    fn gaussian_noise_integrals_match_the_closed_forms() {
        let s: f64 = 40.0;
        let n = Filter::Gaussian {
            sigma_s: s,
            cut: 8.0,
        }
        .noise_integrals(2.0);
        let rp = PI.sqrt();
        assert!((n.w2_per_s * 2.0 * s * rp - 1.0).abs() < 1e-6, "{n:?}");
        assert!(
            (n.dw2_per_s3 * 4.0 * s.powi(3) * rp - 1.0).abs() < 1e-3,
            "{n:?}"
        );
        assert!(
            (n.ddw2_per_s5 * 8.0 * s.powi(5) * rp / 3.0 - 1.0).abs() < 1e-2,
            "{n:?}"
        );
    }

    /// The filtered value of heights with white noise σ_h differentiated twice, as the
    /// filter's weights act on them: σ_h √(Σ (Δ²h_j)² ) r².
    fn twice_differentiated_noise(filter: &Filter, sigma_h: f64, rate: f64) -> f64 {
        let h = filter.impulse_response(rate);
        let at = |j: i64| {
            usize::try_from(j)
                .ok()
                .and_then(|j| h.get(j))
                .copied()
                .unwrap_or(0.0)
        };
        let sum: f64 = (-1..=h.len() as i64)
            .map(|j| (at(j + 1) - 2.0 * at(j) + at(j - 1)).powi(2))
            .sum();
        sigma_h * sum.sqrt() * rate * rate
    }

    #[test]
    fn a_cut_at_three_sigma_passes_differentiated_height_noise() {
        let (sigma_h, rate) = (0.05, 10.0);
        let mgal = |f: &Filter| twice_differentiated_noise(f, sigma_h, rate) * 1e5;
        let whole = mgal(&Filter::Gaussian {
            sigma_s: 120.0,
            cut: 10.0,
        });
        let three = mgal(&Filter::Gaussian {
            sigma_s: 120.0,
            cut: 3.0,
        });
        let six = mgal(&Filter::Gaussian {
            sigma_s: 120.0,
            cut: 6.0,
        });
        assert!(whole < 0.01, "{whole}");
        assert!(three > 1.0, "{three}");
        assert!((six - whole).abs() < 0.01 * whole, "{six} {whole}");
    }

    #[test]
    fn a_filter_longer_than_the_data_is_refused_before_it_is_built() {
        let b = Filter::Butterworth {
            order: 4,
            cutoff_hz: 1e-300,
        };
        assert!(
            b.check(1.0, 3600.0)
                .unwrap_err()
                .contains("longer than the data")
        );
        let g = Filter::Gaussian {
            sigma_s: 1e300,
            cut: 6.0,
        };
        assert!(
            g.check(1.0, 3600.0)
                .unwrap_err()
                .contains("longer than the data")
        );
        assert!(Filter::default().check(1.0, 3600.0).is_ok());
    }

    #[test]
    fn edges_are_renormalised() {
        let g = Filter::Gaussian {
            sigma_s: 5.0,
            cut: 6.0,
        };
        let y = g.apply(&[2.0; 40], 1.0);
        assert!(y.iter().all(|v| (v - 2.0).abs() < 1e-12));
        let ramp: Vec<f64> = (0..400).map(f64::from).collect();
        let y = g.apply(&ramp, 1.0);
        assert!((y[200] - 200.0).abs() < 1e-9);
    }
}
