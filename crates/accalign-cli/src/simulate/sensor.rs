//! The sensor models applied to the truth: the accelerometer triad of conventions §3 with white
//! noise and a bias random walk, a gyroscope triad with bias and white noise, and GNSS position
//! and velocity with white noise.
//!
//! Randomness is reproducible: every draw comes from a [`ChaCha8Rng`] seeded with the
//! scenario's seed, the IMU on stream 0 and the GNSS on stream 1, so changing the GNSS rate
//! does not change the IMU noise. Each IMU sample draws exactly nine standard normals (three
//! accelerometer noise, three bias-walk steps, three gyro noise) and each GNSS epoch six, in
//! that order, whatever the sigmas (a zero sigma still consumes its draw).

use accalign_core::WGS84;
use accalign_core::frames::{Body, Frame, Ned, Vector};
use accalign_core::motion::{NavState, radii_at_height_m};
use accalign_core::sensor::TriadErrors;
use accalign_core::transfer::lever_arm_matrix;
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use super::scenario::{AccelerometerTruth, GnssNoise, GyroscopeTruth};
use super::trajectory::TruthSample;

/// ChaCha8 stream of the IMU draws.
pub const IMU_STREAM: u64 = 0;
/// ChaCha8 stream of the GNSS draws.
pub const GNSS_STREAM: u64 = 1;
/// ChaCha8 stream of the gyro bias-instability draws (three per sample, only when it is set).
pub const GYRO_BIAS_STREAM: u64 = 2;

fn rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}

/// Three independent standard normals as a vector of frame `F`.
fn normal3<F: Frame>(rng: &mut ChaCha8Rng) -> Vector<F> {
    let x: f64 = rng.sample(StandardNormal);
    let y: f64 = rng.sample(StandardNormal);
    let z: f64 = rng.sample(StandardNormal);
    Vector::new(x, y, z)
}

/// One IMU output, body FRD axes of the IMU.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImuReading {
    /// Measured specific force `(I + E) f + b(t) + w` (m/s²).
    pub specific_force_mps2: Vector<Body>,
    /// Measured angular rate `ω_ib^b + b_g + w` (rad/s).
    pub angular_rate_radps: Vector<Body>,
    /// The accelerometer bias in effect, `b0 + random walk` (m/s²).
    pub bias_mps2: Vector<Body>,
    /// The interval the reading covers (s): its rates are means over it when the log records
    /// increments, and the sample period otherwise.
    pub interval_s: f64,
}

/// The IMU error model at a fixed sample rate.
#[derive(Clone, Debug)]
pub struct ImuModel {
    errors: TriadErrors,
    gyro: GyroscopeTruth,
    lever_arm_m: Vector3<f64>,
    /// The Gauss–Markov gyro bias, its per-sample decay and driving σ, and its draws.
    gyro_drift: (Vector<Body>, f64, f64, ChaCha8Rng),
    interval_s: f64,
    accel_sigma_mps2: f64,
    walk_sigma_mps2: f64,
    gyro_sigma_radps: f64,
    walk_mps2: Vector<Body>,
    rng: ChaCha8Rng,
}

impl ImuModel {
    /// The model of `accel` and `gyro` sampled at `imu_hz`, the IMU at `lever_arm_m` (m, body
    /// FRD) from the reference point, drawing from stream [`IMU_STREAM`] of `seed` (and
    /// [`GYRO_BIAS_STREAM`] for a bias instability). Per-sample sigmas: white noise
    /// `density · √(imu_hz)`, walk step `density / √(imu_hz)`.
    pub fn new(
        accel: &AccelerometerTruth,
        gyro: &GyroscopeTruth,
        lever_arm_m: &Vector<Body>,
        seed: u64,
        imu_hz: f64,
    ) -> Self {
        let root = imu_hz.sqrt();
        let decay = (-1.0 / (imu_hz * gyro.bias_correlation_s)).exp();
        let mut drift_rng = rng(seed, GYRO_BIAS_STREAM);
        let sigma = gyro.bias_instability_radps;
        let start = if sigma > 0.0 {
            normal3(&mut drift_rng) * sigma
        } else {
            Vector::zeros()
        };
        Self {
            errors: accel.errors,
            gyro: *gyro,
            lever_arm_m: *lever_arm_m.as_nalgebra(),
            gyro_drift: (
                start,
                decay,
                sigma * (1.0 - decay * decay).sqrt(),
                drift_rng,
            ),
            interval_s: 1.0 / imu_hz,
            accel_sigma_mps2: accel.noise_density_mps2_per_rthz * root,
            walk_sigma_mps2: accel.bias_random_walk_mps2_per_rts / root,
            gyro_sigma_radps: gyro.noise_density_rad_per_rts * root,
            walk_mps2: Vector::zeros(),
            rng: rng(seed, IMU_STREAM),
        }
    }

    /// Per-sample σ of the accelerometer white noise (m/s²).
    pub fn accel_sigma_mps2(&self) -> f64 {
        self.accel_sigma_mps2
    }

    /// Per-sample σ of the gyroscope white noise (rad/s).
    pub fn gyro_sigma_radps(&self) -> f64 {
        self.gyro_sigma_radps
    }

    /// The reading of the next sample; the bias walk then steps once. The IMU reads the
    /// specific force of its own point, `f + L r` ([`lever_arm_matrix`]), and both triads are
    /// turned by the mounting rotation μ: `ω_meas = (I + diag(s_g) + [μ×]) ω + b_g + w`
    /// (theory §12.1).
    pub fn measure(&mut self, truth: &TruthSample) -> ImuReading {
        let white: Vector<Body> = normal3(&mut self.rng);
        let step: Vector<Body> = normal3(&mut self.rng);
        let gyro: Vector<Body> = normal3(&mut self.rng);
        let bias = self.errors.bias_mps2 + self.walk_mps2;
        let w = truth.angular_rate_radps;
        let l = lever_arm_matrix(&w, &truth.angular_acceleration_radps2);
        let at_imu = truth.specific_force_mps2 + Vector::from_nalgebra(l * self.lever_arm_m);
        let f = self.errors.measure(&at_imu) + self.walk_mps2 + white * self.accel_sigma_mps2;
        self.walk_mps2 += step * self.walk_sigma_mps2;
        let [sx, sy, sz] = self.gyro.scale_error;
        let turned = w
            + self.errors.misalignment_rad.cross(&w)
            + Vector::new(sx * w.x(), sy * w.y(), sz * w.z());
        ImuReading {
            specific_force_mps2: f,
            angular_rate_radps: turned
                + self.gyro.bias_radps
                + self.step_gyro_drift()
                + gyro * self.gyro_sigma_radps,
            bias_mps2: bias,
            interval_s: self.interval_s,
        }
    }

    /// The reading of an integrating IMU over one interval, from the truth at its start, middle
    /// and end: [`Self::measure`] of the interval's mean specific force and rate (Simpson's
    /// rule), whose white noise per sample is that of the increments divided by the interval
    /// (density · √rate, as for rates). The rates of the result times the interval are the
    /// increments.
    pub fn measure_interval(
        &mut self,
        start: &TruthSample,
        mid: &TruthSample,
        end: &TruthSample,
    ) -> ImuReading {
        let simpson =
            |a: Vector<Body>, b: Vector<Body>, c: Vector<Body>| (a + b * 4.0 + c) * (1.0 / 6.0);
        let mean = TruthSample {
            specific_force_mps2: simpson(
                start.specific_force_mps2,
                mid.specific_force_mps2,
                end.specific_force_mps2,
            ),
            angular_rate_radps: simpson(
                start.angular_rate_radps,
                mid.angular_rate_radps,
                end.angular_rate_radps,
            ),
            angular_acceleration_radps2: (end.angular_rate_radps - start.angular_rate_radps)
                * (1.0 / self.interval_s),
            ..*end
        };
        self.measure(&mean)
    }

    /// The Gauss–Markov gyro bias of this sample; it then steps once.
    fn step_gyro_drift(&mut self) -> Vector<Body> {
        let (b, decay, sigma, rng) = &mut self.gyro_drift;
        let now = *b;
        if *sigma > 0.0 {
            *b = *b * *decay + normal3::<Body>(rng) * *sigma;
        }
        now
    }
}

/// One GNSS epoch: position and velocity with noise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GnssReading {
    /// Geodetic latitude (rad).
    pub lat_rad: f64,
    /// Longitude (rad), wrapped to (−π, π].
    pub lon_rad: f64,
    /// Height above the WGS-84 ellipsoid (m).
    pub h_m: f64,
    /// Velocity relative to the Earth, NED (m/s).
    pub v_ned_mps: Vector<Ned>,
}

/// The GNSS noise model.
#[derive(Clone, Debug)]
pub struct GnssModel {
    noise: GnssNoise,
    rng: ChaCha8Rng,
}

/// `lon` wrapped to (−π, π] (rad).
pub fn wrap_longitude(lon: f64) -> f64 {
    let pi = core::f64::consts::PI;
    let y = (lon + pi).rem_euclid(2.0 * pi) - pi;
    if y == -pi { pi } else { y }
}

impl GnssModel {
    /// The model of `noise`, drawing from stream [`GNSS_STREAM`] of `seed`.
    pub fn new(noise: &GnssNoise, seed: u64) -> Self {
        Self {
            noise: *noise,
            rng: rng(seed, GNSS_STREAM),
        }
    }

    /// The noise sigmas.
    pub fn noise(&self) -> &GnssNoise {
        &self.noise
    }

    /// The next epoch's reading of the true state `nav`: north/east errors of σ_h metres turned
    /// into latitude/longitude with the radii at the point, a height error of σ_v, and a
    /// velocity error of σ_vel per axis.
    pub fn observe(&mut self, nav: &NavState) -> GnssReading {
        let dp: Vector<Ned> = normal3(&mut self.rng);
        let dv: Vector<Ned> = normal3(&mut self.rng);
        let (rm, rn) = radii_at_height_m(&WGS84, nav.lat_rad, nav.h_m);
        let (sh, sv) = (self.noise.horizontal_sigma_m, self.noise.vertical_sigma_m);
        GnssReading {
            lat_rad: nav.lat_rad + sh * dp.north() / rm,
            lon_rad: wrap_longitude(nav.lon_rad + sh * dp.east() / (rn * nav.lat_rad.cos())),
            h_m: nav.h_m - sv * dp.down(),
            v_ned_mps: nav.v_ned_mps + dv * self.noise.velocity_sigma_mps,
        }
    }
}
