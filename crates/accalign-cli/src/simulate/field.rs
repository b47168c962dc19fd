//! The simulated gravity disturbance and the scalar gravimeter that reads it (theory §15.6).
//!
//! A scenario's `[gravity_field]` is a sum of anomalies with closed-form values at any point
//! and height, placed on a local plane (north and east in km from its origin, through the
//! meridian and prime-vertical radii there). The origin is `origin_latitude_deg`,
//! `origin_longitude_deg` when given — the logs of a campaign then share one field — else the
//! scenario's start:
//!
//! - `[[gravity_field.gaussian]]`: `A exp(−ρ² / (2 s²))`, ρ the horizontal distance from its
//!   centre; the same at every height (a field defined on the survey's flight level).
//! - `[[gravity_field.sphere]]`: a buried sphere of radius R and density contrast Δρ whose
//!   centre lies `depth_m` below the ellipsoid, `δg = G M Z / (ρ² + Z²)^{3/2}` with
//!   `M = 4/3 π R³ Δρ` and `Z = h + depth` (its attraction along the vertical, exact outside
//!   the sphere).
//!
//! The disturbance adds to normal gravity along the down axis, `g_D = γ + δg`, so every reading
//! of the IMU and of the `[gravimeter]` carries it; the deflection that comes with it (a few
//! arc-seconds for these anomalies) is left out.
//!
//! The `[gravimeter]` reads the upward specific force at its own rate, late by `lag_s`, with a
//! constant offset, a linear drift and white noise:
//! `r(t) = f_up(t − lag) + offset + drift · t + w`, t from the first sample.

use std::collections::VecDeque;
use std::f64::consts::PI;

use accalign_core::WGS84;
use accalign_core::gravity::MPS2_TO_MGAL;
use accalign_core::motion::radii_at_height_m;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use super::scenario::{Check, ScenarioError, finite, non_negative, positive};

/// Newton's gravitational constant G (m³ kg⁻¹ s⁻²), CODATA 2018.
pub const GRAVITATIONAL_CONSTANT: f64 = 6.674_30e-11;

/// ChaCha8 stream of the gravimeter's noise (one draw per reading).
pub const GRAVIMETER_STREAM: u64 = 3;

/// Default topic of the simulated gravimeter.
pub const GRAVIMETER_TOPIC: &str = "/gravimeter";

/// `[[gravity_field.gaussian]]` as written and as checked (km, mGal).
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Gaussian {
    /// Centre, north of the plane's origin (km).
    pub north_km: f64,
    /// Centre, east of the plane's origin (km).
    pub east_km: f64,
    /// Peak disturbance A (mGal), either sign.
    pub amplitude_mgal: f64,
    /// Width s (km).
    pub sigma_km: f64,
}

/// `[[gravity_field.sphere]]` as written and as checked.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Sphere {
    /// Centre, north of the plane's origin (km).
    pub north_km: f64,
    /// Centre, east of the plane's origin (km).
    pub east_km: f64,
    /// Depth of the centre below the ellipsoid (m).
    pub depth_m: f64,
    /// Radius R (m), less than the depth.
    pub radius_m: f64,
    /// Density contrast Δρ (kg/m³), either sign.
    pub density_contrast_kg_m3: f64,
}

/// `[gravity_field]` as written.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldFile {
    origin_latitude_deg: Option<f64>,
    origin_longitude_deg: Option<f64>,
    #[serde(default)]
    gaussian: Vec<Gaussian>,
    #[serde(default)]
    sphere: Vec<Sphere>,
}

/// The disturbance field of a scenario, with its local plane.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GravityField {
    /// Latitude of the plane's origin (rad): `origin_latitude_deg`, else the scenario's start.
    pub origin_lat_rad: f64,
    /// Longitude of the origin (rad).
    pub origin_lon_rad: f64,
    /// Metres per radian of latitude at the origin (meridian radius).
    #[serde(skip)]
    m_per_rad_lat: f64,
    /// Metres per radian of longitude at the origin (`N cos φ0`).
    #[serde(skip)]
    m_per_rad_lon: f64,
    /// The Gaussian anomalies.
    pub gaussian: Vec<Gaussian>,
    /// The buried spheres.
    pub sphere: Vec<Sphere>,
}

impl FieldFile {
    /// Checks every anomaly; the plane's origin is `origin_latitude_deg`,
    /// `origin_longitude_deg` when given (so that the logs of a campaign share one field), else
    /// the start `(lat, lon)`; its radii are taken at the start's height `h`.
    pub fn check(self, lat_rad: f64, lon_rad: f64, h_m: f64) -> Check<GravityField> {
        let lat_rad = match self.origin_latitude_deg {
            Some(v) if v.is_finite() && v.abs() <= 89.0 => v.to_radians(),
            Some(v) => {
                return Err(ScenarioError(format!(
                    "gravity_field.origin_latitude_deg = {v} is invalid: it must be within ±89°"
                )));
            }
            None => lat_rad,
        };
        let lon_rad = match self.origin_longitude_deg {
            Some(v) => finite("gravity_field.origin_longitude_deg", v)?.to_radians(),
            None => lon_rad,
        };
        for (i, g) in self.gaussian.iter().enumerate() {
            let key = |k: &str| format!("gravity_field.gaussian[{i}].{k}");
            finite(&key("north_km"), g.north_km)?;
            finite(&key("east_km"), g.east_km)?;
            finite(&key("amplitude_mgal"), g.amplitude_mgal)?;
            positive(&key("sigma_km"), g.sigma_km)?;
        }
        for (i, s) in self.sphere.iter().enumerate() {
            let key = |k: &str| format!("gravity_field.sphere[{i}].{k}");
            finite(&key("north_km"), s.north_km)?;
            finite(&key("east_km"), s.east_km)?;
            finite(&key("density_contrast_kg_m3"), s.density_contrast_kg_m3)?;
            positive(&key("radius_m"), s.radius_m)?;
            if !(s.depth_m.is_finite() && s.depth_m > s.radius_m) {
                return Err(ScenarioError(format!(
                    "{} = {} is invalid: the sphere must lie below the ellipsoid (depth_m > radius_m = {})",
                    key("depth_m"),
                    s.depth_m,
                    s.radius_m
                )));
            }
        }
        let (m, n) = radii_at_height_m(&WGS84, lat_rad, h_m.max(0.0));
        Ok(GravityField {
            origin_lat_rad: lat_rad,
            origin_lon_rad: lon_rad,
            m_per_rad_lat: m,
            m_per_rad_lon: n * lat_rad.cos(),
            gaussian: self.gaussian,
            sphere: self.sphere,
        })
    }
}

impl GravityField {
    /// North and east of the origin (m) of `(lat, lon)` (rad) on the local plane.
    pub fn plane_m(&self, lat_rad: f64, lon_rad: f64) -> (f64, f64) {
        (
            (lat_rad - self.origin_lat_rad) * self.m_per_rad_lat,
            (lon_rad - self.origin_lon_rad) * self.m_per_rad_lon,
        )
    }

    /// The disturbance δg (m/s², positive down: more gravity) at `(lat, lon)` (rad) and height
    /// `h_m` above the ellipsoid.
    pub fn disturbance_mps2(&self, lat_rad: f64, lon_rad: f64, h_m: f64) -> f64 {
        let (n, e) = self.plane_m(lat_rad, lon_rad);
        let gaussians: f64 = self
            .gaussian
            .iter()
            .map(|g| {
                let rho2 = (n - 1e3 * g.north_km).powi(2) + (e - 1e3 * g.east_km).powi(2);
                g.amplitude_mgal * (-rho2 / (2.0 * (1e3 * g.sigma_km).powi(2))).exp()
            })
            .sum::<f64>()
            / MPS2_TO_MGAL;
        let spheres: f64 = self
            .sphere
            .iter()
            .map(|s| {
                let rho2 = (n - 1e3 * s.north_km).powi(2) + (e - 1e3 * s.east_km).powi(2);
                let z = h_m + s.depth_m;
                let mass = 4.0 / 3.0 * PI * s.radius_m.powi(3) * s.density_contrast_kg_m3;
                GRAVITATIONAL_CONSTANT * mass * z / (rho2 + z * z).powf(1.5)
            })
            .sum();
        gaussians + spheres
    }
}

/// `[gravimeter]` as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GravimeterFile {
    rate_hz: f64,
    #[serde(default)]
    noise_mgal: f64,
    #[serde(default)]
    drift_mgal_per_h: f64,
    #[serde(default)]
    offset_mgal: f64,
    #[serde(default)]
    lag_s: f64,
    #[serde(default)]
    units: GravimeterUnits,
    topic: Option<String>,
}

/// Units of the values on a gravimeter channel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GravimeterUnits {
    /// mGal (10⁻⁵ m/s²).
    #[default]
    Mgal,
    /// m/s².
    Mps2,
}

accalign_core::named!(
    GravimeterUnits,
    "gravimeter units",
    [(Mgal, "mgal"), (Mps2, "mps2")]
);

impl GravimeterUnits {
    /// One unit in m/s².
    pub fn to_mps2(self) -> f64 {
        match self {
            Self::Mgal => 1.0 / MPS2_TO_MGAL,
            Self::Mps2 => 1.0,
        }
    }
}

/// The checked `[gravimeter]`: SI units.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Gravimeter {
    /// IMU samples per gravimeter reading.
    #[serde(skip)]
    pub every: u32,
    /// Reading rate (Hz).
    pub rate_hz: f64,
    /// White noise per reading (m/s²).
    pub noise_mps2: f64,
    /// Linear drift (m/s² per s).
    pub drift_mps2_per_s: f64,
    /// Constant offset (m/s²).
    pub offset_mps2: f64,
    /// The readings are late by this (s): the value stamped t is the specific force at t − lag.
    pub lag_s: f64,
    /// Units written.
    pub units: GravimeterUnits,
    /// Topic written.
    pub topic: String,
}

impl GravimeterFile {
    /// Checks the model; `every` is the rate as IMU samples per reading.
    pub fn check(self, every: u32) -> Check<Gravimeter> {
        let mgal = 1.0 / MPS2_TO_MGAL;
        let lag = non_negative("gravimeter.lag_s", self.lag_s)?;
        if lag > 10.0 {
            return Err(ScenarioError(format!(
                "gravimeter.lag_s = {lag} is invalid: it must be at most 10 s"
            )));
        }
        Ok(Gravimeter {
            every,
            rate_hz: self.rate_hz,
            noise_mps2: non_negative("gravimeter.noise_mgal", self.noise_mgal)? * mgal,
            drift_mps2_per_s: finite("gravimeter.drift_mgal_per_h", self.drift_mgal_per_h)? * mgal
                / 3600.0,
            offset_mps2: finite("gravimeter.offset_mgal", self.offset_mgal)? * mgal,
            lag_s: lag,
            units: self.units,
            topic: self.topic.unwrap_or_else(|| GRAVIMETER_TOPIC.to_owned()),
        })
    }

    /// The reading rate as written (Hz), to be checked against the IMU rate.
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }
}

/// The true upward specific force of the last few seconds, to read it `lag` late.
#[derive(Clone, Debug, Default)]
pub struct LagLine {
    samples: VecDeque<(f64, f64)>,
    span_s: f64,
}

impl LagLine {
    /// Keeps at least `lag_s` plus a margin of history.
    pub fn new(lag_s: f64) -> Self {
        Self {
            samples: VecDeque::new(),
            span_s: lag_s + 1.0,
        }
    }

    /// Adds the value `f` at time `t_s` (increasing).
    pub fn push(&mut self, t_s: f64, f: f64) {
        self.samples.push_back((t_s, f));
        while self
            .samples
            .front()
            .is_some_and(|&(t0, _)| t0 < t_s - self.span_s)
        {
            self.samples.pop_front();
        }
    }

    /// The value at `t_s` by linear interpolation, the first value before the start.
    pub fn at(&self, t_s: f64) -> f64 {
        let i = self.samples.partition_point(|&(t, _)| t < t_s);
        match (
            i.checked_sub(1).and_then(|j| self.samples.get(j)),
            self.samples.get(i),
        ) {
            (Some(&(t0, f0)), Some(&(t1, f1))) => f0 + (f1 - f0) * (t_s - t0) / (t1 - t0),
            (None, Some(&(_, f))) | (Some(&(_, f)), None) => f,
            (None, None) => f64::NAN,
        }
    }
}

/// The gravimeter's error model at work: its lag line and its noise stream.
#[derive(Clone, Debug)]
pub struct GravimeterModel {
    model: Gravimeter,
    line: LagLine,
    rng: ChaCha8Rng,
}

impl GravimeterModel {
    /// The model of `g`, its noise drawn from ChaCha8 stream [`GRAVIMETER_STREAM`] of `seed`.
    pub fn new(g: &Gravimeter, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(GRAVIMETER_STREAM);
        Self {
            model: g.clone(),
            line: LagLine::new(g.lag_s),
            rng,
        }
    }

    /// Feeds the true upward specific force at every IMU sample (t from the start, s).
    pub fn push(&mut self, t_s: f64, f_up_mps2: f64) {
        self.line.push(t_s, f_up_mps2);
    }

    /// The reading at `t_s` in the model's units: `f_up(t − lag) + offset + drift t + w`.
    pub fn read(&mut self, t_s: f64) -> f64 {
        let m = &self.model;
        let w: f64 = self.rng.sample(StandardNormal);
        let r = self.line.at(t_s - m.lag_s)
            + m.offset_mps2
            + m.drift_mps2_per_s * t_s
            + m.noise_mps2 * w;
        r / m.units.to_mps2()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(text: &str) -> GravityField {
        let file: FieldFile = toml::from_str(text).expect("field TOML");
        file.check(46f64.to_radians(), 8f64.to_radians(), 1500.0)
            .expect("checked")
    }

    #[test]
    fn sphere_peak_is_g_m_over_z_squared() {
        let f = field(
            "[[sphere]]\nnorth_km = 0\neast_km = 0\ndepth_m = 3000\nradius_m = 1000\ndensity_contrast_kg_m3 = 300\n",
        );
        let mass = 4.0 / 3.0 * PI * 1e9 * 300.0;
        let expected = GRAVITATIONAL_CONSTANT * mass / 4500f64.powi(2);
        let got = f.disturbance_mps2(46f64.to_radians(), 8f64.to_radians(), 1500.0);
        assert!((got / expected - 1.0).abs() < 1e-14, "{got} {expected}");
        // At a horizontal distance ρ = Z the attraction is 2^{-3/2} of the peak.
        let (m, _) = radii_at_height_m(&WGS84, 46f64.to_radians(), 1500.0);
        let north = 46f64.to_radians() + 4500.0 / m;
        let off = f.disturbance_mps2(north, 8f64.to_radians(), 1500.0);
        assert!((off / expected - 2f64.powf(-1.5)).abs() < 1e-12, "{off}");
    }

    #[test]
    fn gaussian_falls_to_e_to_the_minus_half_at_one_sigma() {
        let f =
            field("[[gaussian]]\nnorth_km = 0\neast_km = 2\namplitude_mgal = -20\nsigma_km = 3\n");
        let lat = 46f64.to_radians();
        let (n, e) = f.plane_m(lat, 8f64.to_radians());
        assert_eq!((n, e), (0.0, 0.0));
        let (_, nn) = radii_at_height_m(&WGS84, lat, 1500.0);
        let lon = 8f64.to_radians() + 5000.0 / (nn * lat.cos());
        let got = f.disturbance_mps2(lat, lon, 0.0) * MPS2_TO_MGAL;
        assert!((got + 20.0 * (-0.5f64).exp()).abs() < 1e-12, "{got}");
    }

    #[test]
    fn a_given_origin_is_shared_by_every_start() {
        let text = "origin_latitude_deg = 46.8\norigin_longitude_deg = 8.2\n[[gaussian]]\nnorth_km = 1\neast_km = 2\namplitude_mgal = 10\nsigma_km = 5\n";
        let a: FieldFile = toml::from_str(text).expect("toml");
        let b = a.clone();
        let fa = a
            .check(46.8f64.to_radians(), 8.2f64.to_radians(), 500.0)
            .expect("a");
        let fb = b
            .check(46.5f64.to_radians(), 8.6f64.to_radians(), 500.0)
            .expect("b");
        let (lat, lon) = (46.9f64.to_radians(), 8.4f64.to_radians());
        assert_eq!(
            fa.disturbance_mps2(lat, lon, 1500.0),
            fb.disturbance_mps2(lat, lon, 1500.0)
        );
        assert_eq!(
            fb.plane_m(46.8f64.to_radians(), 8.2f64.to_radians()),
            (0.0, 0.0)
        );
    }

    #[test]
    fn a_sphere_above_the_ellipsoid_is_refused() {
        let file: FieldFile = toml::from_str(
            "[[sphere]]\nnorth_km = 0\neast_km = 0\ndepth_m = 500\nradius_m = 1000\ndensity_contrast_kg_m3 = 300\n",
        )
        .expect("toml");
        let e = file.check(0.0, 0.0, 0.0).expect_err("refused");
        assert!(e.0.contains("gravity_field.sphere[0].depth_m"), "{}", e.0);
    }

    #[test]
    fn lag_line_interpolates() {
        let mut l = LagLine::new(0.5);
        for k in 0..200 {
            let t = f64::from(k) * 0.01;
            l.push(t, 3.0 * t);
        }
        assert!((l.at(1.5 - 0.237) - 3.0 * (1.5 - 0.237)).abs() < 1e-12);
    }
}
