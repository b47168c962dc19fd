//! Static-interval detector for an IMU stream, with thresholds adapted to the measured noise.
//!
//! # Method
//! Samples are cut into windows of `window_s` seconds. For each window the detector keeps the
//! moments of every specific-force and angular-rate axis and of the norms `|f|` and `|ω|`.
//! A window is *quiet* when
//!
//! * the standard deviation of `|f|` is at most `noise_factor` × its `quiet_quantile` quantile
//!   over all windows (the noise floor measured on the log itself), capped at
//!   `max_accel_std_mps2`, and
//! * the RMS of `|ω|` is at most `noise_factor` × its quantile, capped at `max_gyro_rms_radps`,
//!   and
//! * when the log has a velocity source ([`StaticDetector::push_speed`]), the latest speed seen
//!   during the window is at most `max_speed_mps`.
//!
//! An accelerometer cannot tell rest from motion at constant velocity (both read `|f| = g`):
//! without a velocity source, a smooth stretch of straight driving can pass as static. That does
//! not spoil the gravity check (an unaccelerated triad reads gravity either way) but a
//! calibration that needs rest should feed the speed.
//!
//! Runs of quiet windows not separated by a sample gap (an interval longer than half a window,
//! or a stamp going backwards) and lasting at least `min_duration_s` are the static intervals.
//! The detector stores one small record per window, not the samples: memory grows by ~200
//! bytes per window (≈ 7 MB for 10 h at 1 s windows). The IMU rate must be at least a few Hz
//! (windows with fewer than 3 samples are never quiet).

use accalign_core::frames::{Body, Vector};

/// Count, mean and sum of squared deviations (Welford / Chan et al. 1979 for merging).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Moments {
    n: u64,
    mean: f64,
    m2: f64,
}

impl Moments {
    /// Adds one value.
    pub fn push(&mut self, x: f64) {
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
    }

    /// Merges another set of moments into this one.
    pub fn merge(&mut self, o: &Moments) {
        if o.n == 0 {
            return;
        }
        let n = self.n + o.n;
        let d = o.mean - self.mean;
        self.mean += d * o.n as f64 / n as f64;
        self.m2 += o.m2 + d * d * self.n as f64 * o.n as f64 / n as f64;
        self.n = n;
    }

    /// Number of values.
    pub fn count(&self) -> u64 {
        self.n
    }

    /// Mean (0 when empty).
    pub fn mean(&self) -> f64 {
        self.mean
    }

    /// Sample standard deviation (0 with fewer than two values).
    pub fn std(&self) -> f64 {
        if self.n < 2 {
            0.0
        } else {
            (self.m2 / (self.n - 1) as f64).max(0.0).sqrt()
        }
    }

    /// Root mean square `sqrt(mean² + population variance)`.
    pub fn rms(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            (self.mean * self.mean + self.m2 / self.n as f64)
                .max(0.0)
                .sqrt()
        }
    }
}

/// Moments of one stretch of samples.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Stretch {
    start_ns: u64,
    end_ns: u64,
    f: [Moments; 3],
    f_norm: Moments,
    w: [Moments; 3],
    w_norm: Moments,
}

impl Stretch {
    fn push(&mut self, t_ns: u64, f: &Vector<Body>, w: &Vector<Body>) {
        if self.f_norm.count() == 0 {
            self.start_ns = t_ns;
        }
        self.end_ns = t_ns;
        for (m, x) in self.f.iter_mut().zip(f.to_array()) {
            m.push(x);
        }
        for (m, x) in self.w.iter_mut().zip(w.to_array()) {
            m.push(x);
        }
        self.f_norm.push(f.norm());
        self.w_norm.push(w.norm());
    }

    fn merge(&mut self, o: &Stretch) {
        if self.f_norm.count() == 0 {
            *self = *o;
            return;
        }
        self.end_ns = o.end_ns;
        for (a, b) in self.f.iter_mut().zip(&o.f) {
            a.merge(b);
        }
        for (a, b) in self.w.iter_mut().zip(&o.w) {
            a.merge(b);
        }
        self.f_norm.merge(&o.f_norm);
        self.w_norm.merge(&o.w_norm);
    }

    fn samples(&self) -> u64 {
        self.f_norm.count()
    }
}

/// Settings of the detector (defaults in brackets).
#[derive(Clone, Debug, PartialEq)]
pub struct StaticConfig {
    /// Window length (s) [0.5].
    pub window_s: f64,
    /// Shortest static interval reported (s) [1.0].
    pub min_duration_s: f64,
    /// Threshold = this × the noise floor [4.0].
    pub noise_factor: f64,
    /// Quantile of the window statistics taken as noise floor [0.05]: low, so that a log that
    /// is mostly in motion still yields the floor of its few quiet windows.
    pub quiet_quantile: f64,
    /// Upper cap of the `|f|` std threshold (m/s²) [0.2].
    pub max_accel_std_mps2: f64,
    /// Upper cap of the `|ω|` RMS threshold (rad/s) [0.1 ≈ 5.7 °/s, above the noise of the
    /// cheapest MEMS gyros].
    pub max_gyro_rms_radps: f64,
    /// Largest speed (m/s) of a static window when a velocity source is fed [0.05].
    pub max_speed_mps: f64,
}

impl Default for StaticConfig {
    fn default() -> Self {
        Self {
            window_s: 0.5,
            min_duration_s: 1.0,
            noise_factor: 4.0,
            quiet_quantile: 0.05,
            max_accel_std_mps2: 0.2,
            max_gyro_rms_radps: 0.1,
            max_speed_mps: 0.05,
        }
    }
}

/// One static interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticInterval {
    /// First sample time (ns).
    pub start_ns: u64,
    /// Last sample time (ns).
    pub end_ns: u64,
    /// Number of samples.
    pub samples: u64,
    /// Mean specific force, body FRD (m/s²).
    pub mean_f_mps2: Vector<Body>,
    /// Standard deviation of each specific-force axis (m/s²).
    pub f_std_mps2: [f64; 3],
    /// Mean of `|f|` (m/s²).
    pub mean_norm_f_mps2: f64,
    /// Standard deviation of `|f|` (m/s²).
    pub norm_f_std_mps2: f64,
    /// Mean angular rate, body FRD (rad/s).
    pub mean_omega_radps: Vector<Body>,
}

impl StaticInterval {
    fn from_stretch(s: &Stretch) -> Self {
        let mean = |m: &[Moments; 3]| Vector::new(m[0].mean(), m[1].mean(), m[2].mean());
        Self {
            start_ns: s.start_ns,
            end_ns: s.end_ns,
            samples: s.samples(),
            mean_f_mps2: mean(&s.f),
            f_std_mps2: [s.f[0].std(), s.f[1].std(), s.f[2].std()],
            mean_norm_f_mps2: s.f_norm.mean(),
            norm_f_std_mps2: s.f_norm.std(),
            mean_omega_radps: mean(&s.w),
        }
    }

    /// Duration (s) covered by the samples: `samples` sample periods, i.e. the first-to-last
    /// span × n/(n − 1).
    pub fn duration_s(&self) -> f64 {
        stretch_duration_s(self.start_ns, self.end_ns, self.samples)
    }

    /// `|mean f|` (m/s²): the magnitude of the mean specific force, the estimate of `|g|` at
    /// rest (unbiased by noise, unlike the mean of `|f|`).
    pub fn f_norm_mps2(&self) -> f64 {
        self.mean_f_mps2.norm()
    }

    /// Standard error of [`Self::f_norm_mps2`] from the per-axis scatter (m/s²), assuming
    /// white noise: `sqrt(Σ (f̂_i σ_i)²) / sqrt(n)` with `f̂` the unit mean direction.
    pub fn f_norm_std_error_mps2(&self) -> f64 {
        let norm = self.f_norm_mps2();
        if norm == 0.0 || self.samples == 0 {
            return 0.0;
        }
        let dir = self.mean_f_mps2.to_array().map(|c| c / norm);
        let var: f64 = dir
            .iter()
            .zip(self.f_std_mps2)
            .map(|(d, s)| (d * s) * (d * s))
            .sum();
        (var / self.samples as f64).sqrt()
    }
}

/// What the detector found.
#[derive(Clone, Debug, PartialEq)]
pub struct StaticReport {
    /// Static intervals in time order.
    pub intervals: Vec<StaticInterval>,
    /// Noise floor of the window std of `|f|` (m/s²).
    pub accel_noise_mps2: f64,
    /// Noise floor of the window RMS of `|ω|` (rad/s).
    pub gyro_floor_radps: f64,
    /// Threshold applied to the window std of `|f|` (m/s²).
    pub accel_threshold_mps2: f64,
    /// Threshold applied to the window RMS of `|ω|` (rad/s).
    pub gyro_threshold_radps: f64,
    /// Windows examined.
    pub windows: usize,
    /// Windows found quiet.
    pub quiet_windows: usize,
    /// The speed limit (m/s) applied, when a velocity source was fed.
    pub speed_limit_mps: Option<f64>,
}

struct Window {
    stats: Stretch,
    /// A gap or a backwards stamp precedes this window.
    breaks_before: bool,
    /// Largest latest-known speed (m/s) at the window's samples, if a speed was ever fed.
    max_speed_mps: Option<f64>,
}

/// `n` sample periods from the first-to-last span of `n` samples (s).
fn stretch_duration_s(start_ns: u64, end_ns: u64, n: u64) -> f64 {
    let span = end_ns.saturating_sub(start_ns) as f64 * 1e-9;
    if n < 2 {
        span
    } else {
        span * n as f64 / (n - 1) as f64
    }
}

/// Streaming detector: [`push`](Self::push) samples in time order, then [`finish`](Self::finish).
pub struct StaticDetector {
    cfg: StaticConfig,
    window_ns: u64,
    max_gap_ns: u64,
    windows: Vec<Window>,
    current: Stretch,
    current_breaks: bool,
    current_speed: Option<f64>,
    latest_speed: Option<f64>,
    last_ns: Option<u64>,
}

impl StaticDetector {
    /// A detector with `cfg` (non-positive or non-finite window lengths fall back to 1 s).
    pub fn new(cfg: StaticConfig) -> Self {
        let window_s = if cfg.window_s.is_finite() && cfg.window_s > 0.0 {
            cfg.window_s
        } else {
            1.0
        };
        let window_ns = (window_s * 1e9) as u64;
        Self {
            cfg,
            window_ns,
            max_gap_ns: window_ns / 2,
            windows: Vec::new(),
            current: Stretch::default(),
            current_breaks: false,
            current_speed: None,
            latest_speed: None,
            last_ns: None,
        }
    }

    /// Feeds the speed over ground (m/s, any frame: only the magnitude is used); every later IMU
    /// sample is taken to move at this speed until the next one.
    pub fn push_speed(&mut self, speed_mps: f64) {
        if speed_mps.is_finite() {
            self.latest_speed = Some(speed_mps.abs());
        }
    }

    /// Adds a sample: time (ns), specific force and angular rate in body axes (m/s², rad/s).
    pub fn push(&mut self, t_ns: u64, f_mps2: &Vector<Body>, omega_radps: &Vector<Body>) {
        if !(f_mps2.is_finite() && omega_radps.is_finite()) {
            return;
        }
        let broken = self
            .last_ns
            .is_some_and(|last| t_ns < last || t_ns - last > self.max_gap_ns);
        let full = self.current.samples() > 0
            && t_ns.saturating_sub(self.current.start_ns) >= self.window_ns;
        if broken || full {
            self.close_window();
            self.current_breaks = broken;
        }
        self.current.push(t_ns, f_mps2, omega_radps);
        if let Some(v) = self.latest_speed {
            self.current_speed = Some(self.current_speed.map_or(v, |c| c.max(v)));
        }
        self.last_ns = Some(t_ns);
    }

    fn close_window(&mut self) {
        if self.current.samples() > 0 {
            let stats = std::mem::take(&mut self.current);
            let max_speed_mps = self.current_speed.take();
            self.windows.push(Window {
                stats,
                breaks_before: self.current_breaks,
                max_speed_mps,
            });
        }
        self.current_breaks = false;
    }

    /// Classifies the windows and returns the static intervals.
    pub fn finish(mut self) -> StaticReport {
        self.close_window();
        let usable: Vec<&Window> = self
            .windows
            .iter()
            .filter(|w| w.stats.samples() >= 3)
            .collect();
        let accel: Vec<f64> = usable.iter().map(|w| w.stats.f_norm.std()).collect();
        let gyro: Vec<f64> = usable.iter().map(|w| w.stats.w_norm.rms()).collect();
        let accel_noise = quantile(&accel, self.cfg.quiet_quantile);
        let gyro_floor = quantile(&gyro, self.cfg.quiet_quantile);
        let accel_thr = threshold(
            accel_noise,
            self.cfg.noise_factor,
            self.cfg.max_accel_std_mps2,
        );
        let gyro_thr = threshold(
            gyro_floor,
            self.cfg.noise_factor,
            self.cfg.max_gyro_rms_radps,
        );
        let max_speed = self.cfg.max_speed_mps;
        let quiet = |w: &Window| {
            w.stats.samples() >= 3
                && w.stats.f_norm.std() <= accel_thr
                && w.stats.w_norm.rms() <= gyro_thr
                && w.max_speed_mps.is_none_or(|v| v <= max_speed)
        };
        let min_s = self.cfg.min_duration_s;
        let mut intervals = Vec::new();
        let mut run: Option<Stretch> = None;
        let mut quiet_windows = 0;
        for w in &self.windows {
            let is_quiet = quiet(w);
            quiet_windows += usize::from(is_quiet);
            if !is_quiet || w.breaks_before {
                flush(&mut run, min_s, &mut intervals);
            }
            if is_quiet {
                run.get_or_insert_with(Stretch::default).merge(&w.stats);
            }
        }
        flush(&mut run, min_s, &mut intervals);
        StaticReport {
            intervals,
            accel_noise_mps2: accel_noise,
            gyro_floor_radps: gyro_floor,
            accel_threshold_mps2: accel_thr,
            gyro_threshold_radps: gyro_thr,
            windows: self.windows.len(),
            quiet_windows,
            speed_limit_mps: self
                .windows
                .iter()
                .any(|w| w.max_speed_mps.is_some())
                .then_some(max_speed),
        }
    }
}

fn flush(run: &mut Option<Stretch>, min_s: f64, out: &mut Vec<StaticInterval>) {
    if let Some(s) = run.take()
        && stretch_duration_s(s.start_ns, s.end_ns, s.samples()) >= min_s
    {
        out.push(StaticInterval::from_stretch(&s));
    }
}

/// `factor × floor`, capped, and never below a tiny positive value (noiseless synthetic data).
fn threshold(floor: f64, factor: f64, cap: f64) -> f64 {
    (factor * floor).min(cap).max(1e-12)
}

/// The `q` quantile (nearest rank) of `values`; 0 when empty.
fn quantile(values: &[f64], q: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let idx = ((v.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize;
    v[idx.min(v.len() - 1)]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic pseudo-noise in [-1, 1].
    fn noise(i: u64) -> f64 {
        let x = (i
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407)
            >> 11) as f64;
        2.0 * (x / (1u64 << 53) as f64) - 1.0
    }

    #[test]
    fn finds_rest_between_motion() {
        let mut d = StaticDetector::new(StaticConfig::default());
        let dt = 10_000_000; // 100 Hz
        for i in 0..3000u64 {
            let t = i * dt;
            let moving = (1000..2000).contains(&i);
            let a = if moving {
                2.0 * (i as f64 * 0.3).sin()
            } else {
                0.0
            };
            let f = Vector::new(
                a + 0.01 * noise(i),
                0.01 * noise(i + 7),
                -9.81 + 0.01 * noise(i + 13),
            );
            let w = Vector::new(if moving { 0.5 } else { 0.001 * noise(i + 3) }, 0.0, 0.0);
            d.push(t, &f, &w);
        }
        let r = d.finish();
        assert_eq!(r.intervals.len(), 2, "{r:?}");
        assert!(
            r.intervals
                .iter()
                .all(|s| (s.f_norm_mps2() - 9.81).abs() < 1e-3)
        );
        assert!(r.intervals[0].end_ns <= 10 * dt * 100);
        assert!(r.intervals[1].start_ns >= 2000 * dt);
    }

    #[test]
    fn moments_merge_matches_direct() {
        let (mut a, mut b, mut all) = (Moments::default(), Moments::default(), Moments::default());
        for i in 0..100 {
            let x = noise(i) + 5.0;
            if i < 37 {
                a.push(x)
            } else {
                b.push(x)
            }
            all.push(x);
        }
        a.merge(&b);
        assert!((a.mean() - all.mean()).abs() < 1e-12 && (a.std() - all.std()).abs() < 1e-12);
    }
}
