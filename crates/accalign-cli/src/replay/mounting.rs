//! The mounting of the IMU in the body whose attitude the log gives (conventions §4
//! "Mounting", theory §13): the check of the mounting in use against the data, and the words
//! that say what fits instead.
//!
//! The replay compares the specific force measured with the one the attitude and the mounting
//! predict, averaged over the log (the motion term removed): beyond [`WRONG_DEG`] the small-angle
//! estimate cannot hold and the replay stops (exit 65) naming the axis that measures "up", the
//! nearest of the 24 axis-aligned mountings and the fitted one; beyond [`POOR_DEG`] it warns.

use accalign_core::frames::{Body, Rotation, Vector};
use accalign_core::mounting::MountingFit;

use super::records::in_sensor_axes;
use crate::msg::json::Axes;

/// Tilt disagreement (deg) beyond which the replay refuses the mounting.
pub const WRONG_DEG: f64 = 10.0;
/// Tilt disagreement (deg) beyond which the replay warns that the small-angle estimate is poor.
pub const POOR_DEG: f64 = 2.0;
/// Heading disagreement (deg) beyond which the replay refuses the mounting. The heading of the
/// IMU in the body is seen only through horizontal accelerations, which ground robots' wheel
/// odometry gets wrong by several degrees (skid steering): a turned IMU (90°, 180°) is refused,
/// a heading off by tens of degrees is warned about.
pub const WRONG_HEADING_DEG: f64 = 45.0;
/// Heading disagreement (deg) beyond which the replay warns.
pub const POOR_HEADING_DEG: f64 = 10.0;
/// A heading disagreement counts only when it is this many white-noise sigmas.
const HEADING_SIGMAS: f64 = 5.0;

/// The outcome of the check.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// Within [`POOR_DEG`], or nothing to compare.
    Fits,
    /// Between [`POOR_DEG`] and [`WRONG_DEG`]: a warning.
    Poor(String),
    /// Beyond [`WRONG_DEG`]: the error message.
    Wrong(String),
}

/// The FRD ↔ FLU axis swap (a rotation by π about x), its own inverse.
fn flu_swap() -> nalgebra::Matrix3<f64> {
    nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, -1.0, -1.0))
}

/// A mounting `C_imu^body` in FRD axes as the same rotation between FLU axes (REP-103), the
/// form of a ROS transform `imu_link → base_link`.
pub fn to_ros(m: &Rotation<Body, Body>) -> Rotation<Body, Body> {
    Rotation::from_matrix_unchecked(flu_swap() * m.matrix() * flu_swap())
}

/// A ROS mounting (`imu_link` in `base_link`, FLU axes) as the FRD `C_imu^body` the replay uses.
pub fn from_ros(m: &Rotation<Body, Body>) -> Rotation<Body, Body> {
    to_ros(m)
}

/// `ROLL,PITCH,YAW` (deg) of a rotation, rounded to `decimals`.
fn angles(m: &Rotation<Body, Body>, decimals: usize) -> String {
    let a = m.roll_pitch_yaw();
    let deg = |x: f64| {
        let s = format!("{:.*}", decimals, x.to_degrees());
        // No "-0" for a zero angle.
        if s.trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            s.trim_start_matches('-').to_owned()
        } else {
            s
        }
    };
    format!(
        "{},{},{}",
        deg(a.roll_rad),
        deg(a.pitch_rad),
        deg(a.yaw_rad)
    )
}

/// The flags that give mounting `m`: `--mounting R,P,Y` (FRD) and `--mounting-ros R,P,Y`.
pub fn flags(m: &Rotation<Body, Body>, decimals: usize) -> String {
    format!(
        "--mounting={} (or --mounting-ros={})",
        angles(m, decimals),
        angles(&to_ros(m), decimals)
    )
}

/// The signed message axis (`+y`, `-z`, …) along which `v` (sensor FRD) points most.
fn axis_word(v: &Vector<Body>, axes: Axes) -> String {
    let c = in_sensor_axes(v.to_array(), axes);
    let (k, x) = c.iter().enumerate().fold((0, 0.0f64), |best, (k, &x)| {
        if x.abs() > best.1.abs() { (k, x) } else { best }
    });
    format!("{}{}", if x < 0.0 { '-' } else { '+' }, ['x', 'y', 'z'][k])
}

/// The mounting `M Rᵀ` that a fit `R` (expected → measured) of data replayed with mounting `M`
/// calls for.
pub fn corrected(
    mounting: &Rotation<Body, Body>,
    r: &Rotation<Body, Body>,
) -> Rotation<Body, Body> {
    Rotation::from_matrix_unchecked(mounting.matrix() * r.matrix().transpose())
}

/// The check of `mounting` against `fit` (sensor axes `axes` of the messages): the tilt from the
/// mean specific force, the heading from the fitted rotation when the data determine it.
pub fn check(mounting: &Rotation<Body, Body>, fit: &MountingFit, axes: Axes) -> Verdict {
    let Some(tilt) = fit.mean_angle_rad().map(f64::to_degrees) else {
        return Verdict::Fits;
    };
    let heading = fit
        .heading_rad()
        .filter(|(h, sigma)| h.abs() > HEADING_SIGMAS * sigma)
        .map_or(0.0, |(h, _)| h.to_degrees());
    let wrong = tilt > WRONG_DEG || heading.abs() > WRONG_HEADING_DEG;
    if !wrong && tilt <= POOR_DEG && heading.abs() <= POOR_HEADING_DEG {
        return Verdict::Fits;
    }
    let fitted = fit.rotation().map(|r| corrected(mounting, &r.rotation));
    let fitted_text = fitted.map_or_else(String::new, |m| format!("; fitted: {}", flags(&m, 2)));
    let apart = format!("{tilt:.1}° apart in tilt and {heading:.1}° in heading");
    if !wrong {
        return Verdict::Poor(format!(
            "the specific force measured and the one the attitude and the mounting predict are {apart}: the small-angle estimate will be poor; give the mounting{fitted_text}, or use --mounting auto"
        ));
    }
    let up = |v: Option<Vector<Body>>| v.map_or_else(|| "?".to_owned(), |v| axis_word(&v, axes));
    let nearest = corrected(mounting, &fit.nearest_axis_aligned());
    Verdict::Wrong(format!(
        "on average over the log the IMU's {} axis ({}) points up, and the attitude and the mounting in use ({}) put up on its {} axis: {apart}, the IMU is mounted otherwise; the nearest axis-aligned mounting is {}{fitted_text}; give one of them, a /tf_static transform from the IMU's frame to the body's, or --mounting auto",
        up(fit.mean_measured()),
        axes.name(),
        angles(mounting, 2),
        up(fit.mean_expected()),
        flags(&nearest, 0),
    ))
}
