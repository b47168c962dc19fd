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
use accalign_core::transfer::vector_from_rotation;
use serde::Serialize;

use super::records::in_sensor_axes;
use crate::error::Result;
use crate::input::{Input, Roles, Scope, tf};
use crate::msg::json::Axes;
use crate::msg::ros::Odometry;
use crate::msg::{MessageKind, RosMessage};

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

/// Where the mounting of a replay comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum MountingSource {
    /// None given: the IMU's axes are the body's.
    #[default]
    Identity,
    /// `--mounting` or `--mounting-ros` (Python `mounting_deg`).
    Flag,
    /// `--mounting auto`: found from the data by a first pass (theory §13).
    Auto,
    /// The log's transform tree (`/tf_static`, `/tf`), from the IMU's frame to the body's.
    Tf,
}

impl MountingSource {
    /// `identity`, `flag` or `auto`, as the summary names it.
    pub fn name(self) -> &'static str {
        match self {
            MountingSource::Identity => "identity",
            MountingSource::Flag => "flag",
            MountingSource::Auto => "auto",
            MountingSource::Tf => "tf_static",
        }
    }
}

/// The mounting a replay used, for the summary.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MountingReport {
    /// `identity`, `flag` or `auto`.
    pub source: &'static str,
    /// Roll, pitch, yaw (deg) of `C_imu^body` between FRD axes (`--mounting`).
    pub roll_pitch_yaw_deg: [f64; 3],
    /// The same as ROS gives it, FLU axes (`--mounting-ros`).
    pub ros_roll_pitch_yaw_deg: [f64; 3],
    /// With `auto`: 1-sigma of the small rotation about each IMU axis (FRD, deg), the white one
    /// scaled by the scatter of 10 s batches; infinite about an unseen axis.
    pub sigma_deg: Option<[f64; 3]>,
    /// With `tf_static`: the frames of the chain, from the IMU's to the body's.
    pub chain: Option<Vec<String>>,
    /// Why the transform tree gave no mounting, when the log has one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

impl MountingReport {
    /// The report of `mounting` from `source`, with `sigma_rad` for a fitted one.
    pub fn new(
        source: MountingSource,
        mounting: &Rotation<Body, Body>,
        sigma_rad: Option<[f64; 3]>,
    ) -> Self {
        let deg = |m: &Rotation<Body, Body>| {
            let a = m.roll_pitch_yaw();
            [a.roll_rad, a.pitch_rad, a.yaw_rad].map(f64::to_degrees)
        };
        Self {
            source: source.name(),
            roll_pitch_yaw_deg: deg(mounting),
            ros_roll_pitch_yaw_deg: deg(&to_ros(mounting)),
            sigma_deg: sigma_rad.map(|s| s.map(f64::to_degrees)),
            chain: None,
            note: None,
        }
    }
}

/// The mounting the log's transform tree gives: `C_imu^body` (FRD) and the chain of frames.
#[derive(Clone, Debug, PartialEq)]
pub struct TfMounting {
    /// The mounting, FRD axes as `--mounting`.
    pub rotation: Rotation<Body, Body>,
    /// The frames from the IMU's to the body's.
    pub chain: Vec<String>,
}

/// The body frame of an attitude source without one (a `QuaternionStamped`, an INS).
pub const DEFAULT_BODY_FRAME: &str = "base_link";

/// The mounting from the log's `/tf_static` and `/tf`: the chain from the IMU messages'
/// `frame_id` to the attitude source's body (an Odometry's `child_frame_id`, else
/// [`DEFAULT_BODY_FRAME`]). `Ok(Err(why))` when the log has a tree that gives none.
pub fn from_tf(
    input: &Input,
    roles: &Roles,
) -> Result<Option<std::result::Result<TfMounting, String>>> {
    let Some(tree) = tf::read_tree(input)? else {
        return Ok(None);
    };
    let (imu_frame, body_frame) = frames(input, roles)?;
    let Some(imu_frame) = imu_frame.filter(|f| !f.is_empty()) else {
        return Ok(Some(Err(
            "the IMU messages have no frame_id to look up in the transform tree".into(),
        )));
    };
    let found = tree
        .rotation(&imu_frame, &body_frame)
        .map(|(c, chain)| TfMounting {
            rotation: from_ros(&Rotation::from_matrix_unchecked(c)),
            chain,
        });
    Ok(Some(found.ok_or_else(|| {
        format!(
            "the log's transform tree ({} frames) does not connect the IMU's frame {imu_frame} to {body_frame}",
            tree.len()
        )
    })))
}

/// The IMU's frame (of its first message) and the body frame of the attitude source.
fn frames(input: &Input, roles: &Roles) -> Result<(Option<String>, String)> {
    let odometry = roles
        .attitude
        .as_ref()
        .filter(|a| a.kind == MessageKind::RosOdometry)
        .map(|a| a.channel_id);
    let (mut imu, mut body) = (None, None);
    for item in input.stream(roles, Scope::RoleChannels)? {
        let item = item?;
        if imu.is_none()
            && let Some(Ok(sample)) = &item.decoded.imu
        {
            imu = Some(sample.frame_id.clone());
        }
        if body.is_none() && Some(item.message.channel_id) == odometry {
            body = Odometry::decode(&item.message.data)
                .ok()
                .map(|o| o.child_frame_id);
        }
        if imu.is_some() && (body.is_some() || odometry.is_none()) {
            break;
        }
    }
    let body = body
        .filter(|b| !b.is_empty())
        .unwrap_or_else(|| DEFAULT_BODY_FRAME.to_owned());
    Ok((imu, body))
}

/// The mounting `--mounting auto` finds: the fit of `whole` applied to the nominal `mounting`,
/// and its 1-sigma (rad, about the nominal sensor axes): the white one, scaled up by the scatter
/// of the fits of `batches` (10 s each) beyond their own white 1-sigma — the residuals are
/// correlated in time. `None` without samples.
pub fn auto(
    mounting: &Rotation<Body, Body>,
    whole: &MountingFit,
    batches: &[MountingFit],
) -> Option<(Rotation<Body, Body>, [f64; 3])> {
    let fit = whole.rotation()?;
    let r = fit.rotation.matrix();
    let spread: Vec<(nalgebra::Vector3<f64>, [f64; 3])> = batches
        .iter()
        .filter_map(MountingFit::rotation)
        .map(|b| {
            let v = vector_from_rotation(&(r.transpose() * b.rotation.matrix()));
            (v, b.sigma_rad)
        })
        .collect();
    let sigma = core::array::from_fn(|i| {
        // The scatter of the batches about their weighted mean against their own 1-sigma: the
        // white 1-sigma scaled by the square root of the reduced χ² when it exceeds 1.
        let seen: Vec<(f64, f64)> = spread
            .iter()
            .filter(|(_, s)| s[i].is_finite() && s[i] > 0.0)
            .map(|(v, s)| (v[i], 1.0 / (s[i] * s[i])))
            .collect();
        if seen.len() < 4 {
            return fit.sigma_rad[i];
        }
        let w: f64 = seen.iter().map(|(_, w)| w).sum();
        let mean = seen.iter().map(|(v, w)| v * w).sum::<f64>() / w;
        let chi2 = seen
            .iter()
            .map(|(v, w)| w * (v - mean).powi(2))
            .sum::<f64>()
            / (seen.len() - 1) as f64;
        fit.sigma_rad[i] * chi2.max(1.0).sqrt()
    });
    Some((corrected(mounting, &fit.rotation), sigma))
}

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

/// An angle (deg) with `decimals` decimals, never "-0".
pub fn degrees_text(deg: f64, decimals: usize) -> String {
    let s = format!("{deg:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_owned()
    } else {
        s
    }
}

/// `ROLL,PITCH,YAW` (deg) of a rotation, rounded to `decimals`.
fn angles(m: &Rotation<Body, Body>, decimals: usize) -> String {
    let a = m.roll_pitch_yaw();
    let deg = |x: f64| degrees_text(x.to_degrees(), decimals);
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

/// A warning for a static interval whose mean specific force `mean_f` (FRD) is more than
/// [`WRONG_DEG`] from the IMU's up axis, naming the axis that points up (in the message `axes`)
/// and the axis-aligned mounting that would make it up if the vehicle stood level.
pub fn at_rest_warning(mean_f: &Vector<Body>, axes: Axes) -> Option<String> {
    let up = Vector::<Body>::new(0.0, 0.0, -mean_f.norm());
    let mut fit = MountingFit::default();
    fit.push(mean_f, &up);
    let tilt = fit.mean_angle_rad()?.to_degrees();
    (tilt > WRONG_DEG).then(|| {
        let nearest = corrected(&Rotation::identity(), &fit.nearest_axis_aligned());
        format!(
            "at rest the IMU's {} axis ({}) points up, {tilt:.1}° from its z axis: if the vehicle stood level, its mounting is {}; give it to the replay, or a /tf_static transform, or --mounting auto",
            axis_word(mean_f, axes),
            axes.name(),
            flags(&nearest, 0)
        )
    })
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
