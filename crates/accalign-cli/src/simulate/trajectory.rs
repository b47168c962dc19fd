//! The true trajectory: segments planned into smooth profiles of speed, course, height and
//! attitude, position integrated on the WGS-84 ellipsoid, and the true IMU readings.
//!
//! * **Velocity is analytic.** Each segment gives the horizontal ground speed `V(t)`, the
//!   course `k(t)` and the height `h(t)` as closed-form [`Profile`]s (plus a [`Swing`] for heave),
//!   so `v^n = (V cos k, V sin k, −ḣ)` and `dv^n/dt` are exact ([`NavState::from_paper`]).
//! * **Position is integrated**: `φ̇ = v_N/(M + h)`, `λ̇ = v_E/((N + h) cos φ)` by classical
//!   Runge–Kutta (4th order) at `substeps` sub-steps per IMU sample; `h` is analytic. Position
//!   and `dv^n/dt` are therefore consistent to the integrator's error (far below 1e-9 m).
//! * **Attitude is analytic**: vehicle roll = pose offset + swing + coordinated bank
//!   `atan(V k̇ / g)`, pitch = pose offset + swing + flight-path angle `atan(ḣ_climb / V)`,
//!   yaw = course; the IMU is turned by the fixed mounting rotation. `ω_nb^b` follows from the
//!   Euler-angle rates.
//! * **Readings** come from the core: `f^b = C_n^b (D^n − g^n)`
//!   ([`Compensator::expected_reading`]) and
//!   `ω_ib^b = C_n^b (Ω_ie^n + ω_en^n) + ω_nb^b` ([`earth_rate_ned`], [`transport_rate_ned`]).
//!
//! Frames: NED navigation frame, body FRD; the IMU frame is the vehicle frame turned by the
//! mounting (`C_imu^n = C_vehicle^n C_imu^vehicle`).

use accalign_core::compensate::Compensator;
use accalign_core::frames::{Body, Ned, RollPitchYaw, Rotation, Vector};
use accalign_core::gravity::normal_gravity_mps2;
use accalign_core::motion::{
    NavState, PaperMotion, earth_rate_ned, radii_at_height_m, transport_rate_ned,
};
use accalign_core::{Ellipsoid, WGS84};
use core::f64::consts::PI;

use super::field::GravityField;
use super::profile::{Jet, Profile, Swing, Window};
use super::scenario::{
    MAX_ABS_LATITUDE_DEG, MAX_DURATION_S, Scenario, ScenarioError, Segment, Start, TurnTiming, Wave,
};

/// Default ramp (roll-in, pitch-over, jerk limit) of a motion segment (s).
pub const DEFAULT_RAMP_S: f64 = 5.0;
/// Default slew time between static poses (s).
pub const DEFAULT_SLEW_S: f64 = 10.0;
/// Lowest height a trajectory may reach (m above the ellipsoid).
pub const MIN_HEIGHT_M: f64 = -500.0;
/// Below this horizontal speed (m/s) the vehicle counts as stopped.
const STOPPED_MPS: f64 = 1e-9;

/// One planned segment: its profiles in local time `τ = t − t0`.
#[derive(Clone, Debug, PartialEq)]
struct Piece {
    kind: &'static str,
    t0_s: f64,
    duration_s: f64,
    speed: Profile,
    course: Profile,
    climb: Profile,
    roll: Profile,
    pitch: Profile,
    roll_swing: Swing,
    pitch_swing: Swing,
    heave: Swing,
    yaw_swing: Swing,
    coordinated: bool,
}

/// A planned segment as reported: its `type` and its time span (s from the start).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentSpan {
    /// The segment's `type` key (`"turn"`, …; a negative climb is `"descent"`).
    pub kind: &'static str,
    /// Start (s).
    pub start_s: f64,
    /// End (s).
    pub end_s: f64,
}

/// The state carried from one segment to the next while planning.
#[derive(Clone, Copy, Debug)]
struct Carry {
    speed: f64,
    course: f64,
    height: f64,
    roll: f64,
    pitch: f64,
}

/// Profiles of one instant: speed (m/s), course (rad), total height and climb-only height (m),
/// pose offset + swing of roll and pitch (rad).
#[derive(Clone, Copy, Debug)]
struct Kinematics {
    speed: Jet,
    course: Jet,
    height: Jet,
    climb: Jet,
    roll: Jet,
    pitch: Jet,
    yaw_swing: Jet,
    coordinated: bool,
}

/// The planned trajectory of a scenario (see the module documentation).
#[derive(Clone, Debug)]
pub struct Trajectory {
    ell: Ellipsoid,
    start: Start,
    g_bank_mps2: f64,
    mounting: Rotation<Body, Body>,
    compensator: Compensator,
    field: Option<GravityField>,
    pieces: Vec<Piece>,
    duration_s: f64,
}

/// `x` wrapped into (−π, π].
fn wrap_pi(x: f64) -> f64 {
    let y = (x + PI).rem_euclid(2.0 * PI) - PI;
    if y == -PI { PI } else { y }
}

/// The ramp of a segment of `duration_s`: as given, else `DEFAULT_RAMP_S` but at most a third
/// of the segment.
fn default_ramp(ramp_s: Option<f64>, duration_s: f64) -> f64 {
    ramp_s.unwrap_or(DEFAULT_RAMP_S.min(duration_s / 3.0))
}

impl Trajectory {
    /// Plans the scenario's segments. Fails (exit 65) when a segment cannot follow the
    /// previous one: a static segment or a bank-timed turn while moving/stopped, a climb at
    /// zero speed, a height below [`MIN_HEIGHT_M`].
    pub fn new(scenario: &Scenario) -> Result<Self, ScenarioError> {
        if scenario.segments.is_empty() {
            return Err(ScenarioError(
                "the scenario has no [[segment]]: at least one is needed".into(),
            ));
        }
        let ell = WGS84;
        let start = scenario.start;
        let g_bank_mps2 = normal_gravity_mps2(&ell, start.lat_rad, start.h_m.max(0.0));
        let mut carry = Carry {
            speed: start.speed_mps,
            course: start.course_rad,
            height: start.h_m,
            roll: start.roll_rad,
            pitch: start.pitch_rad,
        };
        let mut pieces = Vec::with_capacity(scenario.segments.len());
        let mut t0_s = 0.0;
        for (i, segment) in scenario.segments.iter().enumerate() {
            let piece = plan(segment, &mut carry, t0_s, g_bank_mps2).map_err(|e| {
                ScenarioError(format!("segment {} ({}): {}", i + 1, segment.kind(), e.0))
            })?;
            t0_s += piece.duration_s;
            pieces.push(piece);
        }
        if t0_s > MAX_DURATION_S {
            return Err(ScenarioError(format!(
                "the segments last {t0_s} s: at most {MAX_DURATION_S} s (one week) are allowed"
            )));
        }
        Ok(Self {
            ell,
            start,
            g_bank_mps2,
            mounting: scenario.mounting.rotation(),
            compensator: Compensator::new(ell),
            field: scenario.gravity_field.clone(),
            pieces,
            duration_s: t0_s,
        })
    }

    /// Total duration (s).
    pub fn duration_s(&self) -> f64 {
        self.duration_s
    }

    /// The gravity used by the coordinated-bank law `tan(bank) = V k̇ / g` (m/s²): normal
    /// gravity at the start.
    pub fn bank_gravity_mps2(&self) -> f64 {
        self.g_bank_mps2
    }

    /// The planned segments with their time spans.
    pub fn segments(&self) -> Vec<SegmentSpan> {
        self.pieces
            .iter()
            .map(|p| SegmentSpan {
                kind: p.kind,
                start_s: p.t0_s,
                end_s: p.t0_s + p.duration_s,
            })
            .collect()
    }

    /// Times (s from the start) where the motion is only C² (third derivative jumps): segment
    /// boundaries and the ends of ramps and slews. Smooth everywhere else.
    pub fn joins_s(&self) -> Vec<f64> {
        let mut out = vec![0.0];
        for p in &self.pieces {
            let inner = [p.speed, p.course, p.climb, p.roll, p.pitch]
                .into_iter()
                .flat_map(|x| x.joins_s());
            let swings = [p.roll_swing, p.pitch_swing, p.heave, p.yaw_swing]
                .into_iter()
                .flat_map(|s| s.joins_s());
            out.extend(inner.chain(swings).map(|t| p.t0_s + t));
            out.push(p.t0_s + p.duration_s);
        }
        out.sort_by(f64::total_cmp);
        out.dedup();
        out
    }

    /// The segment at `t_s` and the local time in it (the last one past the end).
    fn piece_at(&self, t_s: f64) -> (&Piece, f64) {
        let i = self
            .pieces
            .partition_point(|p| p.t0_s + p.duration_s <= t_s);
        let p = &self.pieces[i.min(self.pieces.len() - 1)];
        (p, t_s - p.t0_s)
    }

    /// North and east velocity (m/s) and height (m) at `t_s`: the integrator's right-hand side.
    fn horizontal(&self, t_s: f64) -> (f64, f64, f64) {
        let (p, tau) = self.piece_at(t_s);
        let v = p.speed.jet(tau).v;
        let (s, c) = p.course.jet(tau).v.sin_cos();
        (v * c, v * s, p.climb.jet(tau).v + p.heave.jet(tau).v)
    }

    fn kinematics(&self, t_s: f64) -> Kinematics {
        let (p, tau) = self.piece_at(t_s);
        let climb = p.climb.jet(tau);
        Kinematics {
            speed: p.speed.jet(tau),
            course: p.course.jet(tau),
            height: climb + p.heave.jet(tau),
            climb,
            roll: p.roll.jet(tau) + p.roll_swing.jet(tau),
            pitch: p.pitch.jet(tau) + p.pitch_swing.jet(tau),
            yaw_swing: p.yaw_swing.jet(tau),
            coordinated: p.coordinated,
        }
    }

    /// Vehicle roll, pitch, yaw (rad) and their rates (rad/s).
    fn vehicle_euler(&self, k: &Kinematics) -> ([f64; 3], [f64; 3]) {
        let (v, vd) = (k.speed.v, k.speed.d1);
        let (bank, bank_rate) = if k.coordinated {
            let u = v * k.course.d1 / self.g_bank_mps2;
            (
                u.atan(),
                (vd * k.course.d1 + v * k.course.d2) / (self.g_bank_mps2 * (1.0 + u * u)),
            )
        } else {
            (0.0, 0.0)
        };
        let (hd, hdd) = (k.climb.d1, k.climb.d2);
        let (gamma, gamma_rate) = if v > STOPPED_MPS {
            (hd.atan2(v), (hdd * v - hd * vd) / (v * v + hd * hd))
        } else {
            (0.0, 0.0)
        };
        (
            [
                k.roll.v + bank,
                k.pitch.v + gamma,
                k.course.v + k.yaw_swing.v,
            ],
            [
                k.roll.d1 + bank_rate,
                k.pitch.d1 + gamma_rate,
                k.course.d1 + k.yaw_swing.d1,
            ],
        )
    }

    /// A propagator from the start, stepping `substeps` RK4 sub-steps per sample of a
    /// `rate_hz` grid.
    pub fn propagator(&self, rate_hz: f64, substeps: u32) -> Propagator<'_> {
        Propagator {
            traj: self,
            sub_hz: rate_hz * f64::from(substeps.max(1)),
            rate_hz,
            substeps: u64::from(substeps.max(1)),
            j: 0,
            lat: Compensated::new(self.start.lat_rad),
            lon: Compensated::new(self.start.lon_rad),
        }
    }

    /// Number of samples of a `rate_hz` grid from t = 0 to the end inclusive.
    pub fn sample_count(&self, rate_hz: f64) -> u64 {
        // A product within 1e-9 of a whole number counts as that number (t = T is sampled).
        (self.duration_s * rate_hz + 1e-9).floor() as u64 + 1
    }

    /// The navigation state of kinematics `k` at position `(lat, lon)` (rad).
    fn nav_state(k: &Kinematics, lat: f64, lon: f64) -> NavState {
        let motion = PaperMotion {
            speed_mps: k.speed.v,
            course_rad: k.course.v,
            hdot_mps: k.height.d1,
            speed_rate_mps2: k.speed.d1,
            course_rate_radps: k.course.d1,
            hddot_mps2: k.height.d2,
        };
        NavState::from_paper(lat, lon, k.height.v, &motion)
    }

    /// The IMU's attitude `C_b^n`, its rate `ω_ib^b` (rad/s) and the vehicle's Euler angles.
    fn attitude(
        &self,
        k: &Kinematics,
        nav: &NavState,
    ) -> (Rotation<Body, Ned>, Vector<Body>, [f64; 3]) {
        let ([roll, pitch, yaw], rates) = self.vehicle_euler(k);
        let c_vn = Rotation::<Body, Ned>::from_roll_pitch_yaw(RollPitchYaw {
            roll_rad: roll,
            pitch_rad: pitch,
            yaw_rad: yaw,
        });
        let c_bn = self.mounting.and_then(&c_vn);
        let w_nb = self.mounting.inverse() * euler_rates_to_body(roll, pitch, rates);
        let w_in = earth_rate_ned(&self.ell, nav.lat_rad) + transport_rate_ned(&self.ell, nav);
        (c_bn, c_bn.inverse() * w_in + w_nb, [roll, pitch, yaw])
    }

    /// `dω_ib^b/dt` (rad/s²) at `t_s`, by a central difference of the analytic rate over ±0.1 ms
    /// at a fixed position (the position's change in that time is negligible).
    fn angular_acceleration(&self, t_s: f64, lat: f64, lon: f64) -> Vector<Body> {
        const H_S: f64 = 1e-4;
        let rate = |t: f64| {
            let k = self.kinematics(t);
            self.attitude(&k, &Self::nav_state(&k, lat, lon)).1
        };
        (rate(t_s + H_S) - rate(t_s - H_S)) * (0.5 / H_S)
    }

    /// The truth at time `t_s` and position `(lat, lon)` (rad), `index` the grid sample it
    /// belongs to (for the middle of an interval, the sample ending it).
    pub fn truth(&self, index: u64, t_s: f64, lat: f64, lon: f64) -> TruthSample {
        let k = self.kinematics(t_s);
        let nav = Self::nav_state(&k, lat, lon);
        let (c_bn, angular_rate_radps, vehicle_euler_rad) = self.attitude(&k, &nav);
        let disturbance_mps2 = self
            .field
            .as_ref()
            .map_or(0.0, |f| f.disturbance_mps2(lat, lon, nav.h_m));
        // g_D = γ + δg: the disturbance adds to the specific force's up component.
        let up = c_bn.inverse() * Vector::<Ned>::new(0.0, 0.0, -disturbance_mps2);
        TruthSample {
            index,
            t_s,
            nav,
            c_bn,
            specific_force_mps2: self.compensator.expected_reading(&c_bn, &nav) + up,
            disturbance_mps2,
            angular_rate_radps,
            angular_acceleration_radps2: self.angular_acceleration(t_s, lat, lon),
            d_ned_mps2: self.compensator.d_ned(&nav),
            vehicle_euler_rad,
        }
    }
}

/// `ω_nb^b` (rad/s) of the 3-2-1 sequence from roll φ, pitch θ (rad) and the Euler rates
/// `(φ̇, θ̇, ψ̇)` (rad/s): `(φ̇ − ψ̇ sin θ, θ̇ cos φ + ψ̇ sin φ cos θ, −θ̇ sin φ + ψ̇ cos φ cos θ)`.
fn euler_rates_to_body(roll: f64, pitch: f64, rates: [f64; 3]) -> Vector<Body> {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let [rd, pd, yd] = rates;
    Vector::new(
        rd - yd * sp,
        pd * cr + yd * sr * cp,
        -pd * sr + yd * cr * cp,
    )
}

/// Plans one segment from the carried state and updates it to the segment's end.
fn plan(segment: &Segment, c: &mut Carry, t0_s: f64, g: f64) -> Result<Piece, ScenarioError> {
    let hold = |duration_s: f64, kind: &'static str, c: &Carry| Piece {
        kind,
        t0_s,
        duration_s,
        speed: Profile::Constant(c.speed),
        course: Profile::Constant(c.course),
        climb: Profile::Constant(c.height),
        roll: Profile::Constant(c.roll),
        pitch: Profile::Constant(c.pitch),
        roll_swing: no_swing(duration_s),
        pitch_swing: no_swing(duration_s),
        heave: no_swing(duration_s),
        yaw_swing: no_swing(duration_s),
        coordinated: false,
    };
    let kind = segment.kind();
    match *segment {
        Segment::Static {
            duration_s,
            roll_rad,
            pitch_rad,
            yaw_rad,
            slew_s,
        } => {
            if c.speed.abs() > STOPPED_MPS {
                return Err(ScenarioError(format!(
                    "a static segment needs the vehicle stopped, but its speed is {} m/s (add a speed_change to 0 first)",
                    c.speed
                )));
            }
            let slew = slew_s.unwrap_or(DEFAULT_SLEW_S.min(duration_s / 2.0));
            let mut p = hold(duration_s, kind, c);
            let d_roll = roll_rad.map_or(0.0, |r| wrap_pi(r - c.roll));
            let d_pitch = pitch_rad.map_or(0.0, |r| r - c.pitch);
            let d_yaw = yaw_rad.map_or(0.0, |r| wrap_pi(r - c.course));
            p.roll = Profile::step_by(c.roll, d_roll, slew);
            p.pitch = Profile::step_by(c.pitch, d_pitch, slew);
            p.course = Profile::step_by(c.course, d_yaw, slew);
            c.roll += d_roll;
            c.pitch += d_pitch;
            c.course += d_yaw;
            Ok(p)
        }
        Segment::Straight { duration_s } => Ok(hold(duration_s, kind, c)),
        Segment::Turn {
            heading_change_rad,
            timing,
            coordinated,
            ramp_s,
        } => {
            let window = turn_window(heading_change_rad, timing, ramp_s, c.speed, g)?;
            let mut p = hold(window.duration_s, kind, c);
            p.course = Profile::ramp_by(c.course, heading_change_rad, window);
            p.coordinated = coordinated;
            c.course += heading_change_rad;
            Ok(p)
        }
        Segment::Climb {
            height_change_m,
            duration_s,
            ramp_s,
        } => {
            if c.speed <= STOPPED_MPS {
                return Err(ScenarioError(
                    "a climb or descent needs a horizontal speed > 0 (pitch follows the flight-path angle)".into(),
                ));
            }
            check_height(c.height + height_change_m)?;
            let window = Window {
                duration_s,
                ramp_s: default_ramp(ramp_s, duration_s),
            };
            let mut p = hold(duration_s, kind, c);
            p.climb = Profile::ramp_by(c.height, height_change_m, window);
            c.height += height_change_m;
            Ok(p)
        }
        Segment::SpeedChange {
            speed_mps,
            duration_s,
            ramp_s,
        } => {
            let window = Window {
                duration_s,
                ramp_s: default_ramp(ramp_s, duration_s),
            };
            let mut p = hold(duration_s, kind, c);
            if speed_mps != c.speed {
                p.speed = Profile::ramp_by(c.speed, speed_mps - c.speed, window);
            }
            c.speed = speed_mps;
            Ok(p)
        }
        Segment::Swing {
            duration_s,
            roll,
            pitch,
            heave,
            yaw,
            ramp_s,
        } => {
            let longest = [roll, pitch, heave, yaw]
                .iter()
                .map(|w| w.period_s)
                .fold(0.0, f64::max);
            let window = Window {
                duration_s,
                ramp_s: ramp_s.unwrap_or(longest.min(duration_s / 4.0)),
            };
            check_height(c.height - heave.amplitude.abs())?;
            let mut p = hold(duration_s, kind, c);
            p.roll_swing = swing(roll, window);
            p.pitch_swing = swing(pitch, window);
            p.heave = swing(heave, window);
            p.yaw_swing = swing(yaw, window);
            Ok(p)
        }
    }
}

fn no_swing(duration_s: f64) -> Swing {
    swing(
        Wave::default(),
        Window {
            duration_s,
            ramp_s: duration_s / 4.0,
        },
    )
}

fn swing(w: Wave, window: Window) -> Swing {
    Swing {
        amplitude: w.amplitude,
        period_s: w.period_s.max(f64::MIN_POSITIVE),
        window,
    }
}

fn check_height(h_m: f64) -> Result<(), ScenarioError> {
    if h_m >= MIN_HEIGHT_M {
        Ok(())
    } else {
        Err(ScenarioError(format!(
            "the height would reach {h_m} m, below the lowest allowed {MIN_HEIGHT_M} m above the ellipsoid"
        )))
    }
}

/// The course-rate window of a turn: given its duration, or from the plateau rate of a
/// coordinated bank, `k̇ = g tan(bank) / V`.
fn turn_window(
    change: f64,
    timing: TurnTiming,
    ramp_s: Option<f64>,
    speed: f64,
    g: f64,
) -> Result<Window, ScenarioError> {
    match timing {
        TurnTiming::Duration(duration_s) => Ok(Window {
            duration_s,
            ramp_s: default_ramp(ramp_s, duration_s),
        }),
        TurnTiming::Bank(bank) => {
            if speed <= STOPPED_MPS {
                return Err(ScenarioError(
                    "a turn timed by bank_deg needs a horizontal speed > 0 (give duration_s to turn on the spot)".into(),
                ));
            }
            let plateau_s = change.abs() / (g * bank.tan() / speed);
            let ramp = ramp_s.unwrap_or(DEFAULT_RAMP_S).min(plateau_s);
            Ok(Window {
                duration_s: plateau_s + ramp,
                ramp_s: ramp,
            })
        }
    }
}

/// The true state and IMU readings at one sample (noise- and error-free).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TruthSample {
    /// Sample index on the propagator's grid.
    pub index: u64,
    /// Time from the start (s).
    pub t_s: f64,
    /// Position (rad, rad, m; longitude not wrapped), NED velocity (m/s) and `dv^n/dt` (m/s²).
    pub nav: NavState,
    /// Attitude of the IMU body FRD, `C_b^n`.
    pub c_bn: Rotation<Body, Ned>,
    /// True specific force `f^b = C_n^b (D^n − g^n)` (m/s², IMU body FRD), `g^n` normal
    /// gravity plus the scenario's disturbance.
    pub specific_force_mps2: Vector<Body>,
    /// The gravity disturbance δg at the point (m/s², down; 0 without `[gravity_field]`).
    pub disturbance_mps2: f64,
    /// True angular rate `ω_ib^b` (rad/s, IMU body FRD).
    pub angular_rate_radps: Vector<Body>,
    /// Its rate of change `dω_ib^b/dt` (rad/s², IMU body FRD), for the lever-arm terms.
    pub angular_acceleration_radps2: Vector<Body>,
    /// The motion term `D^n` (m/s², NED).
    pub d_ned_mps2: Vector<Ned>,
    /// Roll, pitch, yaw of the vehicle body (rad), before the mounting rotation.
    pub vehicle_euler_rad: [f64; 3],
}

/// The position has left the supported region.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "the trajectory reaches latitude {lat_deg:.4}° at t = {t_s:.3} s, beyond ±{MAX_ABS_LATITUDE_DEG}° (the NED mechanisation is singular at the poles)"
)]
pub struct PolarError {
    /// Latitude reached (deg).
    pub lat_deg: f64,
    /// Time (s).
    pub t_s: f64,
}

/// Steps the position along a [`Trajectory`] on a fixed grid (RK4 sub-steps).
#[derive(Clone, Debug)]
pub struct Propagator<'a> {
    traj: &'a Trajectory,
    rate_hz: f64,
    sub_hz: f64,
    substeps: u64,
    j: u64,
    lat: Compensated,
    lon: Compensated,
}

/// A running sum with Kahan compensation: the rounding of each of the millions of small RK4
/// increments does not accumulate into a random walk of the position (which a numerical second
/// derivative would see as noise of ~1e-6 m/s²).
#[derive(Clone, Copy, Debug)]
struct Compensated {
    sum: f64,
    carry: f64,
}

impl Compensated {
    fn new(x: f64) -> Self {
        Self { sum: x, carry: 0.0 }
    }

    fn add(&mut self, x: f64) {
        let y = x - self.carry;
        let t = self.sum + y;
        self.carry = (t - self.sum) - y;
        self.sum = t;
    }
}

impl Propagator<'_> {
    /// `(φ̇, λ̇)` (rad/s) at time `t_s` and latitude `lat` (rad).
    fn rates(&self, t_s: f64, lat: f64) -> (f64, f64) {
        let (vn, ve, h) = self.traj.horizontal(t_s);
        let (rm, rn) = radii_at_height_m(&self.traj.ell, lat, h);
        (vn / rm, ve / (rn * lat.cos()))
    }

    /// One RK4 sub-step from sub-step index `self.j`.
    fn step(&mut self) {
        let dt = 1.0 / self.sub_hz;
        let t = self.j as f64 / self.sub_hz;
        let lat = self.lat.sum;
        let k1 = self.rates(t, lat);
        let k2 = self.rates(t + 0.5 * dt, lat + 0.5 * dt * k1.0);
        let k3 = self.rates(t + 0.5 * dt, lat + 0.5 * dt * k2.0);
        let k4 = self.rates(t + dt, lat + dt * k3.0);
        self.lat.add(dt / 6.0 * (k1.0 + 2.0 * (k2.0 + k3.0) + k4.0));
        self.lon.add(dt / 6.0 * (k1.1 + 2.0 * (k2.1 + k3.1) + k4.1));
        self.j += 1;
    }

    /// The truth at sample `index` of the grid (`t = index / rate_hz`); indices must not
    /// decrease. [`PolarError`] if the latitude passes ±89°.
    pub fn sample(&mut self, index: u64) -> Result<TruthSample, PolarError> {
        let target = index.saturating_mul(self.substeps);
        while self.j < target {
            self.step();
        }
        let t_s = index as f64 / self.rate_hz;
        let (lat, lon) = (self.lat.sum, self.lon.sum);
        if lat.abs().to_degrees() > MAX_ABS_LATITUDE_DEG {
            return Err(PolarError {
                lat_deg: lat.to_degrees(),
                t_s,
            });
        }
        Ok(self.traj.truth(index, t_s, lat, lon))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_is_half_open() {
        assert!((wrap_pi(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_pi(-0.5) + 0.5).abs() < 1e-15);
        assert!((wrap_pi(1.5 * PI) + 0.5 * PI).abs() < 1e-12);
    }

    #[test]
    fn euler_rates_of_pure_yaw_are_about_body_down_when_level() {
        let w = euler_rates_to_body(0.0, 0.0, [0.0, 0.0, 0.1]);
        assert!((w - Vector::new(0.0, 0.0, 0.1)).norm() < 1e-15);
    }
}
