//! Navigation data at IMU stamps: interpolation, the smoothing differentiator and the gap rule.
//!
//! # The smoothing differentiator
//!
//! Velocity and acceleration come from a local quadratic least-squares fit (a
//! Savitzky–Golay filter evaluated at an arbitrary time): every navigation sample within
//! ±`half_window` of the IMU stamp t is fitted by `c0 + c1 τ + c2 τ²`, τ = t_k − t, and the
//! value, first and second derivative at t are `c0`, `c1`, `2 c2`. The window is centred on t,
//! so the filter has **no delay**: it is non-causal, which a replay of a recorded log can
//! afford (the engine holds IMU samples until the data after t has arrived). Its frequency
//! response is that of a quadratic Savitzky–Golay filter of length W = 2·half_window:
//! the derivative estimates follow a sinusoid of period P with a gain that falls to one half
//! near P ≈ 1.3 W for the second derivative (`tests::second_derivative_gain`), so the default
//! W = 2 s passes manoeuvres slower than about 3 s and suppresses GNSS noise above that.
//!
//! Positions (from a fix channel) give velocity and acceleration by the chain rule on the
//! ellipsoid ([`NavState::from_geodetic_rates`]); a velocity channel, when present, is fitted
//! instead and its derivative gives the acceleration, positions then only place the point.

use std::collections::VecDeque;

use accalign_core::Ellipsoid;
use accalign_core::frames::{Ned, Rotation, Vector};
use accalign_core::motion::{GeodeticRates, NavState};
use nalgebra::UnitQuaternion;

use accalign_core::frames::Body;

/// A time in ns since the Unix epoch (MCAP log or header time).
pub type TimeNs = u64;

/// `t − t0` in seconds: the ns difference rounded once to f64 (as through i128, without its
/// slow conversion), then scaled.
pub fn seconds_between(t: TimeNs, t0: TimeNs) -> f64 {
    if t >= t0 {
        (t - t0) as f64 * 1e-9
    } else {
        -((t0 - t) as f64) * 1e-9
    }
}

/// Options of the navigation track.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NavOptions {
    /// Half length of the smoothing window (ns).
    pub half_window_ns: u64,
    /// Largest spacing of navigation samples around an IMU stamp that may be bridged (ns);
    /// beyond it the IMU sample is flagged, not compensated.
    pub gap_limit_ns: u64,
}

impl Default for NavOptions {
    fn default() -> Self {
        Self {
            half_window_ns: 1_000_000_000,
            gap_limit_ns: 1_000_000_000,
        }
    }
}

/// Why no navigation state could be formed at a stamp.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum NavMiss {
    /// More data may still arrive that the answer needs: ask again later.
    Wait,
    /// The samples around the stamp are farther apart than the gap limit.
    Gap,
    /// The stamp lies before the first or after the last sample of a channel.
    OutsideSpan,
}

impl NavMiss {
    /// Key used in the rejection counts of the summary.
    pub fn key(&self) -> &'static str {
        match self {
            NavMiss::Wait => "waiting",
            NavMiss::Gap => "nav_gap",
            NavMiss::OutsideSpan => "outside_nav_span",
        }
    }
}

/// A time series of 3-vectors with the quadratic-fit and interpolation queries.
#[derive(Clone, Debug, Default)]
pub struct Series3 {
    samples: VecDeque<(TimeNs, [f64; 3])>,
    closed: bool,
}

/// Value, first and second time derivative of a fitted series at one time (units per s, s²).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fit3 {
    /// Fitted value.
    pub value: [f64; 3],
    /// First derivative (per s).
    pub d1: [f64; 3],
    /// Second derivative (per s²).
    pub d2: [f64; 3],
}

impl Series3 {
    /// Appends a sample; samples must come in non-decreasing time (equal stamps are kept).
    pub fn push(&mut self, t: TimeNs, v: [f64; 3]) {
        self.samples.push_back((t, v));
    }

    /// No more samples will come: queries at the end of the series stop waiting.
    pub fn close(&mut self) {
        self.closed = true;
    }

    /// Whether the series has any sample.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Drops samples older than `t` except the last one before it (memory stays bounded).
    pub fn prune_before(&mut self, t: TimeNs) {
        while self.samples.len() > 2 && self.samples[1].0 < t {
            self.samples.pop_front();
        }
    }

    fn bracket(&self, t: TimeNs, gap_limit_ns: u64) -> Result<(usize, usize), NavMiss> {
        bracket(&self.samples, |s| s.0, t, gap_limit_ns, self.closed)
    }

    /// Linear interpolation at `t`.
    pub fn interpolate(&self, t: TimeNs, gap_limit_ns: u64) -> Result<[f64; 3], NavMiss> {
        let (i, j) = self.bracket(t, gap_limit_ns)?;
        let ((ti, vi), (tj, vj)) = (self.samples[i], self.samples[j]);
        let w = if tj > ti {
            (t - ti) as f64 / (tj - ti) as f64
        } else {
            0.0
        };
        Ok(core::array::from_fn(|k| vi[k] + w * (vj[k] - vi[k])))
    }

    /// The quadratic least-squares fit over `t ± half_window_ns` (see the module doc). Needs
    /// the data to reach `t + half_window_ns` (or the series to be closed) and at least three
    /// distinct stamps in the window; with fewer, the fit falls back to a line (d2 = 0) or,
    /// for a single sample, to the value alone.
    pub fn fit(&self, t: TimeNs, opts: &NavOptions) -> Result<Fit3, NavMiss> {
        self.bracket(t, opts.gap_limit_ns)?;
        let hw = opts.half_window_ns;
        let last = self.samples.back().map_or(0, |s| s.0);
        if !self.closed && last < t.saturating_add(hw) {
            return Err(NavMiss::Wait);
        }
        let lo = self.samples.partition_point(|s| s.0 + hw < t);
        let hi = self
            .samples
            .partition_point(|s| s.0 <= t.saturating_add(hw));
        Ok(quadratic_fit(self.samples.range(lo..hi), t))
    }
}

/// Degree of the local polynomial of the smoothing differentiator.
pub const FIT_DEGREE: usize = 3;

/// The indices `(i, j)` of the samples around `t` (`i == j` when a sample is at `t`), after
/// the gap rule: `Wait` past the end of an open series, `OutsideSpan` outside a closed one,
/// `Gap` when the two are more than `gap_limit_ns` apart.
fn bracket<S>(
    samples: &VecDeque<S>,
    time: impl Fn(&S) -> TimeNs,
    t: TimeNs,
    gap_limit_ns: u64,
    closed: bool,
) -> Result<(usize, usize), NavMiss> {
    let end = if closed {
        NavMiss::OutsideSpan
    } else {
        NavMiss::Wait
    };
    let (Some(first), Some(last)) = (samples.front(), samples.back()) else {
        return Err(end);
    };
    if t > time(last) {
        return Err(end);
    }
    if t < time(first) {
        return Err(NavMiss::OutsideSpan);
    }
    let j = samples.partition_point(|s| time(s) < t);
    if time(&samples[j]) == t {
        return Ok((j, j));
    }
    let i = j - 1;
    if time(&samples[j]) - time(&samples[i]) > gap_limit_ns {
        return Err(NavMiss::Gap);
    }
    Ok((i, j))
}

/// Least-squares polynomial `c0 + c1 τ + … + c_d τ^d` (τ in s, d = [`FIT_DEGREE`], lowered
/// when the window holds fewer distinct stamps) through `samples` around `t`; value, first and
/// second derivative at τ = 0.
fn quadratic_fit<'a>(
    samples: impl Iterator<Item = &'a (TimeNs, [f64; 3])> + Clone,
    t: TimeNs,
) -> Fit3 {
    const N: usize = FIT_DEGREE + 1;
    let tau = |s: &(TimeNs, [f64; 3])| seconds_between(s.0, t);
    let mut m = [0.0f64; 2 * N - 1];
    let mut r = [[0.0f64; 3]; N];
    for s in samples.clone() {
        let x = tau(s);
        let mut p = 1.0;
        for mk in m.iter_mut() {
            *mk += p;
            p *= x;
        }
        let mut p = 1.0;
        for rc in r.iter_mut() {
            for (rk, v) in rc.iter_mut().zip(s.1) {
                *rk += p * v;
            }
            p *= x;
        }
    }
    let n = distinct_stamps(samples).min(N);
    // Fixed-size matrices of the degree in use (no allocation per IMU sample); nalgebra's LU
    // is the same code for fixed and dynamic sizes.
    let c: [[f64; 3]; 3] = match n {
        4 => solve_normal_equations::<4>(&m, &r),
        3 => solve_normal_equations::<3>(&m, &r),
        2 => solve_normal_equations::<2>(&m, &r),
        1 => solve_normal_equations::<1>(&m, &r),
        _ => [[0.0; 3]; 3], // no sample in the window: no rate (the value is interpolated)
    };
    Fit3 {
        value: core::array::from_fn(|k| c[k][0]),
        d1: core::array::from_fn(|k| c[k][1]),
        d2: core::array::from_fn(|k| c[k][2]),
    }
}

/// The first `K` normal equations `Σ_j m[i+j] c_j = r[i]` solved for each of the three
/// components: `[c0, c1, 2 c2]` per component (missing coefficients 0). A singular system
/// falls back to the mean value `r[0] / max(m[0], 1)`.
fn solve_normal_equations<const K: usize>(
    m: &[f64; 2 * FIT_DEGREE + 1],
    r: &[[f64; 3]; FIT_DEGREE + 1],
) -> [[f64; 3]; 3]
where
    nalgebra::Const<K>: nalgebra::DimMin<nalgebra::Const<K>, Output = nalgebra::Const<K>>,
{
    let lu = nalgebra::SMatrix::<f64, K, K>::from_fn(|i, j| m[i + j]).lu();
    core::array::from_fn(|k| {
        let b = nalgebra::SVector::<f64, K>::from_fn(|i, _| r[i][k]);
        match lu.solve(&b) {
            Some(c) => [
                c[0],
                c.get(1).copied().unwrap_or(0.0),
                2.0 * c.get(2).copied().unwrap_or(0.0),
            ],
            None => [b[0] / m[0].max(1.0), 0.0, 0.0],
        }
    })
}

fn distinct_stamps<'a>(samples: impl Iterator<Item = &'a (TimeNs, [f64; 3])>) -> usize {
    let mut n = 0;
    let mut prev = None;
    for s in samples {
        if prev != Some(s.0) {
            n += 1;
            prev = Some(s.0);
        }
    }
    n
}

/// Attitude samples `C_b^n` with slerp between them.
#[derive(Clone, Debug, Default)]
pub struct AttitudeSeries {
    samples: VecDeque<(TimeNs, UnitQuaternion<f64>)>,
    closed: bool,
}

impl AttitudeSeries {
    /// Appends a sample in non-decreasing time.
    pub fn push(&mut self, t: TimeNs, c_bn: &Rotation<Body, Ned>) {
        let q = UnitQuaternion::from_rotation_matrix(c_bn.as_nalgebra());
        self.samples.push_back((t, q));
    }

    /// No more samples will come.
    pub fn close(&mut self) {
        self.closed = true;
    }

    /// Whether the series has any sample.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Drops samples older than `t` except the last one before it.
    pub fn prune_before(&mut self, t: TimeNs) {
        while self.samples.len() > 2 && self.samples[1].0 < t {
            self.samples.pop_front();
        }
    }

    /// `C_b^n` at `t` by spherical linear interpolation of the bracketing samples.
    pub fn at(&self, t: TimeNs, gap_limit_ns: u64) -> Result<Rotation<Body, Ned>, NavMiss> {
        let (i, j) = bracket(&self.samples, |s| s.0, t, gap_limit_ns, self.closed)?;
        let ((ti, qi), (tj, qj)) = (self.samples[i], self.samples[j]);
        let w = if tj > ti {
            (t - ti) as f64 / (tj - ti) as f64
        } else {
            0.0
        };
        let q = qi.try_slerp(&qj, w, 1e-12).unwrap_or(qi);
        Ok(Rotation::from_nalgebra(q.to_rotation_matrix()))
    }
}

/// Position (and optionally velocity) channels combined into navigation states at IMU stamps.
#[derive(Clone, Debug, Default)]
pub struct NavTrack {
    /// Geodetic positions `(lat rad, lon rad unwrapped, h m)`.
    pub positions: Series3,
    /// NED velocities (m/s), when the log has a velocity channel.
    pub velocities: Series3,
    last_lon: Option<f64>,
}

impl NavTrack {
    /// Appends a fix; the longitude is unwrapped so that the series is continuous.
    pub fn push_position(&mut self, t: TimeNs, lat_rad: f64, lon_rad: f64, h_m: f64) {
        let lon = match self.last_lon {
            Some(prev) => prev + wrap_pi(lon_rad - prev),
            None => lon_rad,
        };
        self.last_lon = Some(lon);
        self.positions.push(t, [lat_rad, lon, h_m]);
    }

    /// Appends an NED velocity (m/s).
    pub fn push_velocity(&mut self, t: TimeNs, v: &Vector<Ned>) {
        self.velocities.push(t, v.to_array());
    }

    /// No more navigation data will come.
    pub fn close(&mut self) {
        self.positions.close();
        self.velocities.close();
    }

    /// Drops data no query at or after `t` can need.
    pub fn prune_before(&mut self, t: TimeNs, opts: &NavOptions) {
        let keep = t.saturating_sub(opts.half_window_ns);
        self.positions.prune_before(keep);
        self.velocities.prune_before(keep);
    }

    /// The navigation state at `t`: from the velocity channel when there is one, else from
    /// the positions by the smoothing differentiator (module doc).
    pub fn state_at(
        &self,
        ell: &Ellipsoid,
        t: TimeNs,
        opts: &NavOptions,
    ) -> Result<NavState, NavMiss> {
        if self.velocities.is_empty() {
            let f = self.positions.fit(t, opts)?;
            let p = self.positions.interpolate(t, opts.gap_limit_ns)?;
            let d1 = GeodeticRates {
                lat: f.d1[0],
                lon: f.d1[1],
                h: f.d1[2],
            };
            let d2 = GeodeticRates {
                lat: f.d2[0],
                lon: f.d2[1],
                h: f.d2[2],
            };
            return Ok(NavState::from_geodetic_rates(
                ell,
                p[0],
                wrap_pi(p[1]),
                p[2],
                &d1,
                &d2,
            ));
        }
        let p = self.positions.interpolate(t, opts.gap_limit_ns)?;
        let (v, a) = self.velocity_at(t, opts)?;
        Ok(NavState {
            lat_rad: p[0],
            lon_rad: wrap_pi(p[1]),
            h_m: p[2],
            v_ned_mps: v,
            a_ned_mps2: a,
        })
    }

    /// NED velocity (m/s) and its derivative (m/s², smoothing differentiator) at `t` from the
    /// velocity channel.
    pub fn velocity_at(
        &self,
        t: TimeNs,
        opts: &NavOptions,
    ) -> Result<(Vector<Ned>, Vector<Ned>), NavMiss> {
        let f = self.velocities.fit(t, opts)?;
        let v = self.velocities.interpolate(t, opts.gap_limit_ns)?;
        Ok((
            Vector::new(v[0], v[1], v[2]),
            Vector::new(f.d1[0], f.d1[1], f.d1[2]),
        ))
    }
}

/// `x` wrapped to (−π, π].
fn wrap_pi(x: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let y = x - tau * (x / tau).round();
    if y <= -std::f64::consts::PI {
        y + tau
    } else {
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_between_rounds_like_the_signed_difference() {
        let mut x = 0x2545_f491_4f6c_dd1du64;
        for _ in 0..100_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let (t, t0) = (x >> (x & 63), x.rotate_left(17) >> ((x >> 6) & 63));
            let want = (t as i128 - t0 as i128) as f64 * 1e-9;
            assert_eq!(seconds_between(t, t0).to_bits(), want.to_bits(), "{t} {t0}");
        }
        assert_eq!(seconds_between(5, 5).to_bits(), 0.0f64.to_bits());
        assert_eq!(seconds_between(0, u64::MAX), -(u64::MAX as f64) * 1e-9);
    }

    const S: u64 = 1_000_000_000;

    fn series(f: impl Fn(f64) -> f64, rate_hz: f64, seconds: f64) -> Series3 {
        let mut s = Series3::default();
        let n = (rate_hz * seconds) as u64;
        for k in 0..=n {
            let t = k as f64 / rate_hz;
            s.push((t * 1e9) as u64, [f(t), 0.0, 0.0]);
        }
        s.close();
        s
    }

    #[test]
    fn quadratic_is_reproduced_exactly_between_samples() {
        let s = series(|t| 3.0 + 2.0 * t - 0.25 * t * t, 10.0, 20.0);
        let f = s.fit(7 * S + 330_000_000, &NavOptions::default()).unwrap();
        let t = 7.33;
        assert!((f.value[0] - (3.0 + 2.0 * t - 0.25 * t * t)).abs() < 1e-9);
        assert!((f.d1[0] - (2.0 - 0.5 * t)).abs() < 1e-9);
        assert!((f.d2[0] + 0.5).abs() < 1e-9);
    }

    /// Gain of the second-derivative estimate on a sinusoid of period P for the default 2 s
    /// window: near 1 for slow motion, one half near P = 1.3 W (documented in the module).
    #[test]
    fn second_derivative_gain() {
        let gain = |period: f64| {
            let w = std::f64::consts::TAU / period;
            let s = series(|t| (w * t).sin(), 10.0, 40.0);
            let t = 20.0;
            let f = s.fit((t * 1e9) as u64, &NavOptions::default()).unwrap();
            f.d2[0] / (-w * w * (w * t).sin())
        };
        assert!((gain(30.0) - 1.0).abs() < 0.02, "slow: {}", gain(30.0));
        let g = gain(2.6);
        assert!((0.35..0.65).contains(&g), "P = 1.3 W: gain {g}");
    }

    #[test]
    fn gap_and_wait_and_span() {
        let mut s = Series3::default();
        s.push(0, [0.0; 3]);
        s.push(5 * S, [1.0; 3]);
        let o = NavOptions::default();
        assert_eq!(s.interpolate(2 * S, o.gap_limit_ns), Err(NavMiss::Gap));
        assert_eq!(s.interpolate(6 * S, o.gap_limit_ns), Err(NavMiss::Wait));
        s.close();
        assert_eq!(
            s.interpolate(6 * S, o.gap_limit_ns),
            Err(NavMiss::OutsideSpan)
        );
        assert_eq!(s.interpolate(5 * S, o.gap_limit_ns), Ok([1.0; 3]));
    }

    #[test]
    fn longitude_unwraps_across_the_antimeridian() {
        let mut track = NavTrack::default();
        let step = 1e-6;
        for k in 0..40u64 {
            let lon = std::f64::consts::PI - 20.0 * step + k as f64 * step;
            track.push_position(k * S / 10, 0.1, wrap_pi(lon), 100.0);
        }
        track.close();
        let st = track
            .state_at(&accalign_core::WGS84, 2 * S, &NavOptions::default())
            .unwrap();
        let ve = st.v_ned_mps.east();
        let expected =
            accalign_core::WGS84.radii(0.1).prime_vertical_m * 0.1f64.cos() * step * 10.0
                + 100.0 * 0.1f64.cos() * step * 10.0;
        assert!((ve - expected).abs() < 1e-6, "{ve} vs {expected}");
    }
}
