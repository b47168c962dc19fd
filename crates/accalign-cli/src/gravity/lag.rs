//! The time lag of the measurement against the navigation data (theory §15.4): the lag τ
//! that best lines up the measurement's fast part with the navigation-derived vertical
//! acceleration, `m(t) ≈ β D(t − τ)`.
//!
//! Both series are high-passed alike (their mean over ±[`HIGH_PASS_HALF_S`] removed), so that
//! the disturbance, the drift and γ drop out and what remains is the vertical acceleration of
//! the vehicle. The lag is searched on the navigation grid within ±`max_lag` for the largest
//! correlation, refined by a parabola through the peak, then by Gauss–Newton on `(β, τ)`. Its
//! 1-sigma is the least-squares one, `s² (JᵀJ)⁻¹`, inflated for the residuals' correlation
//! from sample to sample (an AR(1) factor `√((1 + ρ)/(1 − ρ))`).

/// Half length of the high-pass's moving mean (s).
pub const HIGH_PASS_HALF_S: f64 = 10.0;

/// Smallest correlation at the peak that is taken as a lag.
pub const MIN_CORRELATION: f64 = 0.5;

/// A time series on increasing times.
#[derive(Clone, Copy, Debug)]
pub struct Series<'a> {
    /// Times (s), increasing.
    pub t_s: &'a [f64],
    /// Values.
    pub x: &'a [f64],
}

/// The estimated lag.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lag {
    /// The measurement is late by this (s): its value stamped t belongs to t − τ.
    pub lag_s: f64,
    /// 1-sigma (s).
    pub sigma_s: f64,
    /// The fitted gain β (≈ 1).
    pub gain: f64,
    /// Correlation of the two high-passed series at the lag.
    pub correlation: f64,
    /// Measurement samples used.
    pub samples: usize,
}

/// `x` minus its mean over `t ± half_s` (two pointers over prefix sums).
pub fn high_pass(s: Series<'_>, half_s: f64) -> Vec<f64> {
    let n = s.x.len();
    let mut prefix = Vec::with_capacity(n + 1);
    prefix.push(0.0);
    for v in s.x {
        prefix.push(prefix.last().copied().unwrap_or(0.0) + v);
    }
    let (mut lo, mut hi) = (0, 0);
    (0..n)
        .map(|i| {
            // Bounded by i on both sides, so that stamps out of order cannot run off the ends.
            while lo < i && s.t_s[lo] < s.t_s[i] - half_s {
                lo += 1;
            }
            hi = hi.max(i + 1);
            while hi < n && s.t_s[hi] <= s.t_s[i] + half_s {
                hi += 1;
            }
            s.x[i] - (prefix[hi] - prefix[lo]) / (hi - lo) as f64
        })
        .collect()
}

/// Linear interpolation of `(t, x)` at `at` (inside the span).
fn interpolate(t: &[f64], x: &[f64], at: f64) -> f64 {
    let j = t.partition_point(|&v| v < at).clamp(1, t.len() - 1);
    let w = (at - t[j - 1]) / (t[j] - t[j - 1]);
    x[j - 1] + w * (x[j] - x[j - 1])
}

struct Problem<'a> {
    m: Vec<f64>,
    tm: Vec<f64>,
    ta: &'a [f64],
    a: Vec<f64>,
}

impl Problem<'_> {
    fn a_at(&self, t: f64) -> f64 {
        interpolate(self.ta, &self.a, t)
    }

    fn correlation(&self, tau: f64) -> f64 {
        let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
        for (&t, &m) in self.tm.iter().zip(&self.m) {
            let a = self.a_at(t - tau);
            sxy += m * a;
            sxx += m * m;
            syy += a * a;
        }
        sxy / (sxx * syy).sqrt()
    }

    /// Gauss–Newton on (β, τ) from `tau`; returns (β, τ, σ_τ).
    fn refine(&self, mut tau: f64, step_s: f64) -> (f64, f64, f64) {
        let mut beta = 1.0;
        let mut sigma = f64::NAN;
        for _ in 0..5 {
            let (mut jbb, mut jbt, mut jtt, mut gb, mut gt) = (0.0, 0.0, 0.0, 0.0, 0.0);
            let mut residuals = Vec::with_capacity(self.m.len());
            for (&t, &m) in self.tm.iter().zip(&self.m) {
                let a = self.a_at(t - tau);
                let da =
                    (self.a_at(t - tau + step_s) - self.a_at(t - tau - step_s)) / (2.0 * step_s);
                // r = m − β a(t − τ); ∂r/∂β = −a, ∂r/∂τ = β ȧ.
                let r = m - beta * a;
                let (jb, jt) = (-a, beta * da);
                jbb += jb * jb;
                jbt += jb * jt;
                jtt += jt * jt;
                gb += jb * r;
                gt += jt * r;
                residuals.push(r);
            }
            let det = jbb * jtt - jbt * jbt;
            let db = -(jtt * gb - jbt * gt) / det;
            let dt = -(jbb * gt - jbt * gb) / det;
            beta += db;
            tau += dt;
            let n = residuals.len() as f64;
            let s2 = residuals.iter().map(|r| r * r).sum::<f64>() / (n - 2.0);
            sigma = (s2 * jbb / det).sqrt() * ar1_inflation(&residuals);
            if dt.abs() < 1e-7 {
                break;
            }
        }
        (beta, tau, sigma)
    }
}

/// `√((1 + ρ)/(1 − ρ))`, ρ the lag-one autocorrelation of `r` (at least 0).
fn ar1_inflation(r: &[f64]) -> f64 {
    let num: f64 = r.windows(2).map(|w| w[0] * w[1]).sum();
    let den: f64 = r.iter().map(|v| v * v).sum();
    let rho = (num / den).clamp(0.0, 0.999);
    ((1.0 + rho) / (1.0 - rho)).sqrt()
}

/// Estimates the lag of `measurement` against the navigation acceleration `nav` within
/// ±`max_lag_s`. Errors (one line): too little overlap, no correlation, a lag at the edge of
/// the search.
pub fn estimate(measurement: Series<'_>, nav: Series<'_>, max_lag_s: f64) -> Result<Lag, String> {
    let (Some(&a0), Some(&a1)) = (nav.t_s.first(), nav.t_s.last()) else {
        return Err("no navigation data to find the lag against".into());
    };
    if nav.t_s.len() < 2 || a1 <= a0 {
        return Err("too little navigation data to find the lag against (give --lag)".into());
    }
    let margin = max_lag_s + 1.0;
    let m_hp = high_pass(measurement, HIGH_PASS_HALF_S);
    let a = high_pass(nav, HIGH_PASS_HALF_S);
    let keep = |t: f64| t > a0 + HIGH_PASS_HALF_S + margin && t < a1 - HIGH_PASS_HALF_S - margin;
    let (tm, m): (Vec<f64>, Vec<f64>) = measurement
        .t_s
        .iter()
        .zip(&m_hp)
        .filter(|(t, _)| keep(**t))
        .map(|(t, v)| (*t, *v))
        .unzip();
    if m.len() < 100 {
        return Err(format!(
            "only {} measurement samples overlap the navigation data: too few to find the lag (give --lag)",
            m.len()
        ));
    }
    let p = Problem {
        m,
        tm,
        ta: nav.t_s,
        a,
    };
    let step = (a1 - a0) / (nav.t_s.len() - 1) as f64;
    let steps = (max_lag_s / step).ceil() as i64;
    let scan: Vec<(f64, f64)> = (-steps..=steps)
        .map(|k| {
            let tau = k as f64 * step;
            (tau, p.correlation(tau))
        })
        .collect();
    let (best, &(tau0, c0)) = scan
        .iter()
        .enumerate()
        .max_by(|x, y| x.1.1.total_cmp(&y.1.1))
        .ok_or("an empty lag search")?;
    if c0.is_nan() || c0 < MIN_CORRELATION {
        return Err(format!(
            "the measurement does not follow the navigation's vertical acceleration (correlation {c0:.2} at best, within ±{max_lag_s} s): check the channel or give --lag"
        ));
    }
    if best == 0 || best == scan.len() - 1 {
        return Err(format!(
            "the best lag ({tau0:+.3} s) lies at the edge of the search: widen --max-lag (now {max_lag_s} s) or give --lag"
        ));
    }
    let (ym, yp) = (scan[best - 1].1, scan[best + 1].1);
    let vertex = 0.5 * (ym - yp) / (ym - 2.0 * c0 + yp);
    let (gain, lag_s, sigma_s) = p.refine(tau0 + vertex * step, step);
    Ok(Lag {
        lag_s,
        sigma_s,
        gain,
        correlation: p.correlation(lag_s),
        samples: p.m.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn accel(t: f64) -> f64 {
        0.2 * (2.0 * std::f64::consts::PI * t / 15.0).sin() + 0.05 * (t / 3.1).cos()
    }

    #[test]
    fn finds_a_known_lag_between_two_rates() {
        let ta: Vec<f64> = (0..60_000).map(|k| f64::from(k) * 0.01).collect();
        let a: Vec<f64> = ta.iter().map(|&t| accel(t)).collect();
        let tm: Vec<f64> = (0..6_000).map(|k| f64::from(k) * 0.1).collect();
        // Late by 0.3374 s, plus a slow drift and an offset the high-pass removes.
        let m: Vec<f64> = tm
            .iter()
            .map(|&t| accel(t - 0.3374) + 9.8 + 1e-4 * t)
            .collect();
        let lag =
            estimate(Series { t_s: &tm, x: &m }, Series { t_s: &ta, x: &a }, 1.0).expect("lag");
        assert!((lag.lag_s - 0.3374).abs() < 1e-4, "{lag:?}");
        assert!(lag.correlation > 0.99, "{lag:?}");
    }

    #[test]
    fn stamps_out_of_order_do_not_run_off_the_ends() {
        let t = [5.0, 1.0, 30.0, 2.0, 0.5];
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(high_pass(Series { t_s: &t, x: &x }, 10.0).len(), 5);
        let one = [1.0];
        let s = Series { t_s: &one, x: &one };
        assert!(estimate(s, s, 1.0).is_err());
    }

    #[test]
    fn no_correlation_is_an_error() {
        let ta: Vec<f64> = (0..20_000).map(|k| f64::from(k) * 0.01).collect();
        let a: Vec<f64> = ta.iter().map(|&t| accel(t)).collect();
        let m: Vec<f64> = ta.iter().map(|&t| (t * 7.77).sin()).collect();
        let e = estimate(Series { t_s: &ta, x: &m }, Series { t_s: &ta, x: &a }, 1.0)
            .expect_err("refused");
        assert!(e.contains("does not follow"), "{e}");
    }
}
