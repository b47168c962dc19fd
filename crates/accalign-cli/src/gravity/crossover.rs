//! Lines and crossovers (theory §15.8): where two lines of a campaign cross, both measured the
//! same disturbance; their difference there is the survey's internal error. The RMS of the
//! differences is reported before and after a bias per line is fitted by least squares over
//! the whole network (minimum norm: the biases sum to zero on each connected part).

use accalign_core::WGS84;
use accalign_core::motion::radii_at_height_m;
use nalgebra::{DMatrix, DVector};

use super::profile::Columns;

/// Slowest speed of a line (m/s).
pub const MIN_LINE_SPEED_MPS: f64 = 5.0;
/// Largest course change within a line from its first epoch (deg).
pub const MAX_LINE_COURSE_CHANGE_DEG: f64 = 5.0;
/// Shortest line (s).
pub const MIN_LINE_S: f64 = 60.0;
/// Largest height difference of two lines at a crossing that is compared (m).
pub const MAX_CROSSING_HEIGHT_DIFFERENCE_M: f64 = 100.0;

/// A straight, steady stretch of one profile: epochs `first..=last`.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Line {
    /// Name, `LOG#k` (k from 1 in time order).
    pub name: String,
    /// Index of the profile in the campaign.
    #[serde(skip)]
    pub profile: usize,
    /// First epoch.
    pub first: usize,
    /// Last epoch.
    pub last: usize,
    /// Mean course (deg, clockwise from north).
    pub course_deg: f64,
    /// Start and end time (s from the log's first message).
    pub span_s: [f64; 2],
}

/// Lines of profile `index` (named after `log`): runs of epochs away from the ends, faster
/// than [`MIN_LINE_SPEED_MPS`], within [`MAX_LINE_COURSE_CHANGE_DEG`] of their first course,
/// at least [`MIN_LINE_S`] long.
pub fn lines(c: &Columns, index: usize, log: &str) -> Vec<Line> {
    let course = |i: usize| c.v_ne_mps[i][1].atan2(c.v_ne_mps[i][0]);
    let usable =
        |i: usize| !c.edge[i] && c.v_ne_mps[i][0].hypot(c.v_ne_mps[i][1]) > MIN_LINE_SPEED_MPS;
    let mut out = Vec::new();
    let mut i = 0;
    let n = c.t_s.len();
    while i < n {
        if !usable(i) {
            i += 1;
            continue;
        }
        let c0 = course(i);
        let mut j = i;
        while j + 1 < n
            && usable(j + 1)
            && angle_between(course(j + 1), c0).to_degrees() <= MAX_LINE_COURSE_CHANGE_DEG
        {
            j += 1;
        }
        if c.t_s[j] - c.t_s[i] >= MIN_LINE_S {
            let (s, co) = (i..=j).fold((0.0, 0.0), |(s, co), q| {
                (s + course(q).sin(), co + course(q).cos())
            });
            out.push(Line {
                name: format!("{log}#{}", out.len() + 1),
                profile: index,
                first: i,
                last: j,
                course_deg: s.atan2(co).to_degrees().rem_euclid(360.0),
                span_s: [c.t_s[i], c.t_s[j]],
            });
        }
        i = j + 1;
    }
    out
}

/// Names of the logs for their lines: the file stem, or the path where two logs share one.
pub fn log_names(paths: &[&std::path::Path]) -> Vec<String> {
    let stem = |p: &std::path::Path| {
        p.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    paths
        .iter()
        .map(|p| {
            let shared = paths.iter().filter(|q| stem(q) == stem(p)).count() > 1;
            if shared {
                p.display().to_string()
            } else {
                stem(p)
            }
        })
        .collect()
}

fn angle_between(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(2.0 * std::f64::consts::PI);
    d.min(2.0 * std::f64::consts::PI - d)
}

/// One crossing of two lines.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Crossing {
    /// First line's name.
    pub line_a: String,
    /// Second line's name.
    pub line_b: String,
    /// Latitude, longitude (deg).
    pub position_deg: [f64; 2],
    /// Time on each line (s from its log's first message).
    pub t_s: [f64; 2],
    /// Disturbance on each line (mGal).
    pub disturbance_mgal: [f64; 2],
    /// Predicted 1-sigma on each line (mGal).
    pub sigma_mgal: [f64; 2],
    /// `a − b` (mGal).
    pub difference_mgal: f64,
    /// `a − b` after the line biases (mGal).
    pub adjusted_mgal: f64,
}

/// The network's result.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Network {
    /// The lines.
    pub lines: Vec<Line>,
    /// Bias of each line (mGal), in the order of `lines`.
    pub line_bias_mgal: Vec<f64>,
    /// The crossings.
    pub crossings: Vec<Crossing>,
    /// RMS of the differences (mGal).
    pub rms_mgal: f64,
    /// RMS after the adjustment (mGal).
    pub rms_adjusted_mgal: f64,
}

/// A local plane for all profiles: north, east (m) from `origin` (deg).
struct Plane {
    lat0: f64,
    lon0: f64,
    m: f64,
    n_cos: f64,
}

impl Plane {
    fn new(lat0_deg: f64, lon0_deg: f64) -> Self {
        let lat0 = lat0_deg.to_radians();
        let (m, n) = radii_at_height_m(&WGS84, lat0, 0.0);
        Self {
            lat0,
            lon0: lon0_deg.to_radians(),
            m,
            n_cos: n * lat0.cos(),
        }
    }

    fn at(&self, lat_deg: f64, lon_deg: f64) -> [f64; 2] {
        [
            (lat_deg.to_radians() - self.lat0) * self.m,
            (lon_deg.to_radians() - self.lon0) * self.n_cos,
        ]
    }
}

/// Where segments p0→p1 and q0→q1 cross: the fractions along each.
fn intersect(p0: [f64; 2], p1: [f64; 2], q0: [f64; 2], q1: [f64; 2]) -> Option<(f64, f64)> {
    let r = [p1[0] - p0[0], p1[1] - p0[1]];
    let s = [q1[0] - q0[0], q1[1] - q0[1]];
    let den = r[0] * s[1] - r[1] * s[0];
    if den.abs() < 1e-12 {
        return None;
    }
    let w = [q0[0] - p0[0], q0[1] - p0[1]];
    let u = (w[0] * s[1] - w[1] * s[0]) / den;
    let v = (w[0] * r[1] - w[1] * r[0]) / den;
    ((0.0..1.0).contains(&u) && (0.0..1.0).contains(&v)).then_some((u, v))
}

fn lerp(x: &[f64], i: usize, f: f64) -> f64 {
    x[i] + f * (x[i + 1] - x[i])
}

/// Every crossing of two different lines of `profiles`, at heights within
/// [`MAX_CROSSING_HEIGHT_DIFFERENCE_M`], and the adjusted network.
pub fn network(profiles: &[&Columns], lines: Vec<Line>) -> Network {
    let Some(first) = profiles.iter().copied().find(|c| !c.t_s.is_empty()) else {
        return adjust(lines, Vec::new());
    };
    let plane = Plane::new(first.lat_deg[0], first.lon_deg[0]);
    let xy: Vec<Vec<[f64; 2]>> = profiles
        .iter()
        .map(|c| {
            c.lat_deg
                .iter()
                .zip(&c.lon_deg)
                .map(|(a, b)| plane.at(*a, *b))
                .collect()
        })
        .collect();
    let mut crossings = Vec::new();
    for (ia, a) in lines.iter().enumerate() {
        for b in &lines[ia + 1..] {
            let (ca, cb) = (profiles[a.profile], profiles[b.profile]);
            let (pa, pb) = (&xy[a.profile], &xy[b.profile]);
            for i in a.first..a.last {
                for j in b.first..b.last {
                    let Some((u, v)) = intersect(pa[i], pa[i + 1], pb[j], pb[j + 1]) else {
                        continue;
                    };
                    if (lerp(&ca.h_m, i, u) - lerp(&cb.h_m, j, v)).abs()
                        > MAX_CROSSING_HEIGHT_DIFFERENCE_M
                    {
                        continue;
                    }
                    let (ga, gb) = (
                        lerp(&ca.disturbance_mgal, i, u),
                        lerp(&cb.disturbance_mgal, j, v),
                    );
                    crossings.push(Crossing {
                        line_a: a.name.clone(),
                        line_b: b.name.clone(),
                        position_deg: [lerp(&ca.lat_deg, i, u), lerp(&ca.lon_deg, i, u)],
                        t_s: [lerp(&ca.t_s, i, u), lerp(&cb.t_s, j, v)],
                        disturbance_mgal: [ga, gb],
                        sigma_mgal: [lerp(&ca.sigma_mgal, i, u), lerp(&cb.sigma_mgal, j, v)],
                        difference_mgal: ga - gb,
                        adjusted_mgal: ga - gb,
                    });
                }
            }
        }
    }
    adjust(lines, crossings)
}

fn rms(x: impl Iterator<Item = f64>) -> f64 {
    let (n, s) = x.fold((0usize, 0.0), |(n, s), v| (n + 1, s + v * v));
    if n == 0 {
        f64::NAN
    } else {
        (s / n as f64).sqrt()
    }
}

/// The minimum-norm least-squares line biases for the crossings' differences.
fn adjust(lines: Vec<Line>, mut crossings: Vec<Crossing>) -> Network {
    let index = |name: &str| lines.iter().position(|l| l.name == name).unwrap_or(0);
    let (m, n) = (crossings.len(), lines.len());
    let mut a = DMatrix::<f64>::zeros(m, n);
    let d = DVector::from_iterator(m, crossings.iter().map(|c| c.difference_mgal));
    for (r, c) in crossings.iter().enumerate() {
        a[(r, index(&c.line_a))] += 1.0;
        a[(r, index(&c.line_b))] -= 1.0;
    }
    let bias = if m == 0 {
        DVector::zeros(n)
    } else {
        (a.transpose() * &a)
            .svd(true, true)
            .solve(&(a.transpose() * &d), 1e-9)
            .unwrap_or_else(|_| DVector::zeros(n))
    };
    for c in &mut crossings {
        c.adjusted_mgal = c.difference_mgal - (bias[index(&c.line_a)] - bias[index(&c.line_b)]);
    }
    Network {
        rms_mgal: rms(crossings.iter().map(|c| c.difference_mgal)),
        rms_adjusted_mgal: rms(crossings.iter().map(|c| c.adjusted_mgal)),
        line_bias_mgal: bias.iter().copied().collect(),
        lines,
        crossings,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn logs_sharing_a_stem_are_named_by_their_path() {
        let (a, b, c) = (
            std::path::Path::new("d1/line.mcap"),
            std::path::Path::new("d2/line.mcap"),
            std::path::Path::new("tie.mcap"),
        );
        assert_eq!(
            log_names(&[a, b, c]),
            ["d1/line.mcap", "d2/line.mcap", "tie"]
        );
    }

    #[test]
    fn segments_cross_where_expected() {
        let (u, v) = intersect([0.0, 0.0], [2.0, 0.0], [1.0, -1.0], [1.0, 3.0]).expect("crossing");
        assert!((u - 0.5).abs() < 1e-15 && (v - 0.25).abs() < 1e-15);
        assert!(intersect([0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]).is_none());
    }

    fn line(name: &str) -> Line {
        Line {
            name: name.into(),
            profile: 0,
            first: 0,
            last: 1,
            course_deg: 0.0,
            span_s: [0.0, 1.0],
        }
    }

    fn crossing(a: &str, b: &str, d: f64) -> Crossing {
        Crossing {
            line_a: a.into(),
            line_b: b.into(),
            position_deg: [0.0; 2],
            t_s: [0.0; 2],
            disturbance_mgal: [d, 0.0],
            sigma_mgal: [0.0; 2],
            difference_mgal: d,
            adjusted_mgal: d,
        }
    }

    #[test]
    fn pure_line_biases_are_removed_exactly() {
        // Biases +1, −2 on the two parallel lines, 0.5 on the tie line: every difference is
        // explained, the biases sum to zero.
        let lines = vec![line("a"), line("b"), line("t")];
        let x = vec![
            crossing("a", "t", 0.5),
            crossing("b", "t", -2.5),
            crossing("a", "t", 0.5),
        ];
        let n = adjust(lines, x);
        assert!(n.rms_mgal > 1.0);
        assert!(n.rms_adjusted_mgal < 1e-12, "{n:?}");
        assert!(n.line_bias_mgal.iter().sum::<f64>().abs() < 1e-12);
        assert!((n.line_bias_mgal[0] - n.line_bias_mgal[1] - 3.0).abs() < 1e-12);
    }
}
