//! Ties and drift (theory §15.5): readings at rest at a base station of known gravity fix the
//! measurement's offset, and two or more of them a linear drift.
//!
//! At a tie, the measurement averaged over the interval is compared with the station's
//! absolute gravity: `o_k = mean(m) − g_k`. At rest the motion term is zero; the navigation's
//! own D is not subtracted there, since its mean over an interval is the difference of two
//! noisy velocities over the interval's length (0.01 m/s over 300 s is 3 mGal). A straight line
//! `o(t) = a + b (t − t̄)` is fitted to the `o_k` by least squares, each weighted by its
//! number of readings; one tie fixes `a` alone. `o(t)` is removed from the measurement. The
//! 1-sigma of `o(t)` comes from the readings' white noise through the fit.
//!
//! Without `--tie`, the intervals at rest are found in the data ([`find_rest`]); their gravity
//! is then taken as normal gravity at the point (the station's own disturbance unknown, so the
//! profile's level is relative to it), which the report says.

use accalign_core::gravity::MPS2_TO_MGAL;

/// Horizontal speed below which the vehicle counts as at rest (m/s).
pub const REST_SPEED_MPS: f64 = 0.2;
/// Shortest interval at rest taken as a tie (s).
pub const MIN_REST_S: f64 = 60.0;
/// Trimmed from both ends of a detected interval at rest (s).
pub const REST_TRIM_S: f64 = 5.0;
/// Default largest drift accepted (mGal/h).
pub const DEFAULT_MAX_DRIFT_MGAL_PER_H: f64 = 10.0;
/// Largest residual of a tie against the drift line, with three or more ties (mGal).
pub const MAX_TIE_RESIDUAL_MGAL: f64 = 1.0;

/// A tie as given on the command line: `[LOG=]START,END,GRAVITY_mGal`, the log named by its
/// file name or stem when several are profiled together.
#[derive(Clone, Debug, PartialEq)]
pub struct TieSpec {
    /// The log it belongs to (file name or stem); none: every log.
    pub log: Option<String>,
    /// Start (s from the log's first message).
    pub start_s: f64,
    /// End (s from the log's first message).
    pub end_s: f64,
    /// Absolute gravity at the sensor (mGal); none: normal gravity at the point.
    pub gravity_mgal: Option<f64>,
}

impl TieSpec {
    /// Whether the tie belongs to the log at `path` (no log named: every log).
    pub fn applies_to(&self, path: &std::path::Path) -> bool {
        let named = |p: Option<&std::ffi::OsStr>| {
            p.is_some_and(|n| Some(n.to_string_lossy().as_ref()) == self.log.as_deref())
        };
        self.log.is_none() || named(path.file_name()) || named(path.file_stem())
    }
}

impl std::str::FromStr for TieSpec {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        let (log, s) = match text.rsplit_once('=') {
            Some((log, rest)) => (Some(log.trim().to_owned()), rest),
            None => (None, text),
        };
        let v: Vec<f64> = s
            .split(',')
            .map(|p| p.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| format!("`{s}` is not [LOG=]START,END,GRAVITY_mGal (three numbers)"))?;
        match v.as_slice() {
            &[start_s, end_s, g] if start_s.is_finite() && end_s > start_s && g.is_finite() => {
                Ok(Self {
                    log,
                    start_s,
                    end_s,
                    gravity_mgal: Some(g),
                })
            }
            [_, _, _] => Err(format!(
                "`{s}`: the tie's END must be after its START and every value finite"
            )),
            _ => Err(format!(
                "`{s}` is not START,END,GRAVITY_mGal (three numbers)"
            )),
        }
    }
}

/// One tie as used.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Tie {
    /// Start (s from the log's first message).
    pub start_s: f64,
    /// End (s).
    pub end_s: f64,
    /// Gravity at the station (mGal).
    pub gravity_mgal: f64,
    /// `"given"` (from `--tie`) or `"normal gravity"` (found at rest, its disturbance unknown).
    pub source: &'static str,
    /// Mean measurement over the interval (mGal).
    pub reading_mgal: f64,
    /// Samples averaged (on the IMU's grid).
    pub readings: usize,
    /// Offset `o_k` (mGal).
    pub offset_mgal: f64,
    /// Residual against the fitted drift line (mGal).
    pub residual_mgal: f64,
}

/// The fitted offset line and its covariance.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Drift {
    /// The ties.
    pub ties: Vec<Tie>,
    /// Offset at the reference time (mGal).
    pub offset_mgal: f64,
    /// Drift (mGal/h); 0 with one tie.
    pub drift_mgal_per_h: f64,
    /// 1-sigma of the drift (mGal/h).
    pub drift_sigma_mgal_per_h: f64,
    /// Reference time t̄ (s from the first message).
    pub reference_s: f64,
    #[serde(skip)]
    cov: [[f64; 2]; 2],
}

impl Drift {
    /// No tie: nothing removed.
    pub fn none() -> Self {
        Self {
            ties: Vec::new(),
            offset_mgal: 0.0,
            drift_mgal_per_h: 0.0,
            drift_sigma_mgal_per_h: 0.0,
            reference_s: 0.0,
            cov: [[0.0; 2]; 2],
        }
    }

    /// The offset to remove at `t_s` (m/s²).
    pub fn offset_mps2(&self, t_s: f64) -> f64 {
        (self.offset_mgal + self.drift_mgal_per_h * (t_s - self.reference_s) / 3600.0)
            / MPS2_TO_MGAL
    }

    /// 1-sigma of [`Self::offset_mps2`] at `t_s` (m/s²).
    pub fn sigma_mps2(&self, t_s: f64) -> f64 {
        let u = (t_s - self.reference_s) / 3600.0;
        let c = &self.cov;
        (c[0][0] + 2.0 * u * c[0][1] + u * u * c[1][1])
            .max(0.0)
            .sqrt()
            / MPS2_TO_MGAL
    }
}

/// What a tie is measured on: per sample the time, the measurement and γ (m/s²).
#[derive(Clone, Copy, Debug)]
pub struct TieData<'a> {
    /// Times (s from the first message).
    pub t_s: &'a [f64],
    /// The measurement, lag applied (m/s²); NaN where there is none.
    pub measurement_mps2: &'a [f64],
    /// Normal gravity (m/s²).
    pub gamma_mps2: &'a [f64],
}

/// Intervals at rest: horizontal speed below [`REST_SPEED_MPS`] for at least [`MIN_REST_S`],
/// trimmed by [`REST_TRIM_S`] at both ends.
pub fn find_rest(t_s: &[f64], speed_mps: &[f64]) -> Vec<TieSpec> {
    let mut out = Vec::new();
    let mut start: Option<f64> = None;
    let close = |from: f64, to: f64, out: &mut Vec<TieSpec>| {
        if to - from >= MIN_REST_S {
            out.push(TieSpec {
                log: None,
                start_s: from + REST_TRIM_S,
                end_s: to - REST_TRIM_S,
                gravity_mgal: None,
            });
        }
    };
    for (i, (&t, &v)) in t_s.iter().zip(speed_mps).enumerate() {
        match (v < REST_SPEED_MPS, start) {
            (true, None) => start = Some(t),
            (false, Some(s)) => {
                close(s, t_s[i.saturating_sub(1)], &mut out);
                start = None;
            }
            _ => {}
        }
    }
    if let (Some(s), Some(&last)) = (start, t_s.last()) {
        close(s, last, &mut out);
    }
    out
}

/// One tie measured on `data`.
fn tie(spec: &TieSpec, data: &TieData<'_>) -> Result<Tie, String> {
    let idx: Vec<usize> = (0..data.t_s.len())
        .filter(|&i| {
            (spec.start_s..=spec.end_s).contains(&data.t_s[i])
                && data.measurement_mps2[i].is_finite()
        })
        .collect();
    if idx.len() < 10 {
        return Err(format!(
            "the tie {:.1}..{:.1} s holds {} measurement samples: at least 10 are needed",
            spec.start_s,
            spec.end_s,
            idx.len()
        ));
    }
    let n = idx.len() as f64;
    let reading = idx.iter().map(|&i| data.measurement_mps2[i]).sum::<f64>() / n * MPS2_TO_MGAL;
    let (gravity, source) = match spec.gravity_mgal {
        Some(g) => (g, "given"),
        None => (
            idx.iter().map(|&i| data.gamma_mps2[i]).sum::<f64>() / n * MPS2_TO_MGAL,
            "normal gravity",
        ),
    };
    Ok(Tie {
        start_s: spec.start_s,
        end_s: spec.end_s,
        gravity_mgal: gravity,
        source,
        reading_mgal: reading,
        readings: idx.len(),
        offset_mgal: reading - gravity,
        residual_mgal: 0.0,
    })
}

/// Fits the drift line to `specs` on `data`; `sigma_mps2` is the measurement's white noise per
/// reading and `interval_s` its reading interval, so that a tie of duration T holds T / Δt
/// independent readings whatever grid it is averaged on. Errors (one line): a tie with too few
/// samples, a drift beyond `max_drift`, a tie off the line by more than
/// [`MAX_TIE_RESIDUAL_MGAL`].
pub fn fit(
    specs: &[TieSpec],
    data: &TieData<'_>,
    sigma_mps2: f64,
    interval_s: f64,
    max_drift_mgal_per_h: f64,
) -> Result<Drift, String> {
    if specs.is_empty() {
        return Ok(Drift::none());
    }
    let mut ties = specs
        .iter()
        .map(|s| tie(s, data))
        .collect::<Result<Vec<_>, _>>()?;
    let sigma_mgal = sigma_mps2 * MPS2_TO_MGAL;
    let w: Vec<f64> = ties
        .iter()
        .map(|t| ((t.end_s - t.start_s) / interval_s.max(1e-9)).max(1.0))
        .collect();
    let mid = |t: &Tie| 0.5 * (t.start_s + t.end_s);
    let wsum: f64 = w.iter().sum();
    let reference = ties.iter().zip(&w).map(|(t, w)| w * mid(t)).sum::<f64>() / wsum;
    let u: Vec<f64> = ties.iter().map(|t| (mid(t) - reference) / 3600.0).collect();
    let suu: f64 = u.iter().zip(&w).map(|(u, w)| w * u * u).sum();
    let a = ties
        .iter()
        .zip(&w)
        .map(|(t, w)| w * t.offset_mgal)
        .sum::<f64>()
        / wsum;
    let two = ties.len() >= 2 && suu > 0.0;
    let b = if two {
        ties.iter()
            .zip(&w)
            .zip(&u)
            .map(|((t, w), u)| w * u * t.offset_mgal)
            .sum::<f64>()
            / suu
    } else {
        0.0
    };
    let s2 = sigma_mgal * sigma_mgal;
    let cov = [[s2 / wsum, 0.0], [0.0, if two { s2 / suu } else { 0.0 }]];
    for (t, u) in ties.iter_mut().zip(&u) {
        t.residual_mgal = t.offset_mgal - a - b * u;
    }
    if b.abs() > max_drift_mgal_per_h {
        return Err(format!(
            "the ties disagree: their readings drift by {b:+.2} mGal/h ({}), more than --max-drift {max_drift_mgal_per_h} mGal/h",
            ties.iter()
                .map(|t| format!(
                    "{:.0}..{:.0} s: offset {:+.2} mGal",
                    t.start_s, t.end_s, t.offset_mgal
                ))
                .collect::<Vec<_>>()
                .join("; ")
        ));
    }
    if let Some(t) = ties
        .iter()
        .find(|t| t.residual_mgal.abs() > MAX_TIE_RESIDUAL_MGAL)
    {
        return Err(format!(
            "the ties disagree: the tie {:.0}..{:.0} s lies {:+.2} mGal off the drift line through the others, more than {MAX_TIE_RESIDUAL_MGAL} mGal",
            t.start_s, t.end_s, t.residual_mgal
        ));
    }
    Ok(Drift {
        ties,
        offset_mgal: a,
        drift_mgal_per_h: b,
        drift_sigma_mgal_per_h: cov[1][1].sqrt(),
        reference_s: reference,
        cov,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn data(offset_mgal: f64, drift_mgal_per_h: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..36_000).map(|k| f64::from(k) * 0.1).collect();
        let g = 980_000.0;
        let m = t
            .iter()
            .map(|&t| (g + offset_mgal + drift_mgal_per_h * t / 3600.0) / MPS2_TO_MGAL)
            .collect();
        (t, m, vec![g / MPS2_TO_MGAL; 36_000])
    }

    #[test]
    fn two_ties_give_offset_and_drift() {
        let (t, m, gamma) = data(150.0, 2.5);
        let d = TieData {
            t_s: &t,
            measurement_mps2: &m,
            gamma_mps2: &gamma,
        };
        let specs =
            ["100,400,980000", "3000,3500,980000"].map(|s| s.parse::<TieSpec>().expect("tie"));
        let drift = fit(&specs, &d, 1e-5, 0.1, 10.0).expect("fit");
        assert!((drift.drift_mgal_per_h - 2.5).abs() < 1e-9, "{drift:?}");
        assert!(
            (drift.offset_mps2(2000.0) * MPS2_TO_MGAL - (150.0 + 2.5 * 2000.0 / 3600.0)).abs()
                < 1e-6
        );
    }

    #[test]
    fn too_much_drift_is_refused() {
        let (t, m, gamma) = data(0.0, 40.0);
        let d = TieData {
            t_s: &t,
            measurement_mps2: &m,
            gamma_mps2: &gamma,
        };
        let specs =
            ["100,400,980000", "3000,3500,980000"].map(|s| s.parse::<TieSpec>().expect("tie"));
        let e = fit(&specs, &d, 1e-5, 0.1, 10.0).expect_err("refused");
        assert!(e.contains("drift by +40.00 mGal/h"), "{e}");
    }

    #[test]
    fn rest_is_found_and_trimmed() {
        let t: Vec<f64> = (0..1000).map(f64::from).collect();
        let v: Vec<f64> = t
            .iter()
            .map(|&t| {
                if (100.0..300.0).contains(&t) {
                    0.0
                } else {
                    50.0
                }
            })
            .collect();
        let r = find_rest(&t, &v);
        assert_eq!(r.len(), 1);
        assert_eq!((r[0].start_s, r[0].end_s), (105.0, 294.0));
    }

    #[test]
    fn bad_specs_are_refused() {
        for bad in ["1,2", "5,3,980000", "a,b,c", "1,2,3,4", "x.mcap=1,2"] {
            assert!(bad.parse::<TieSpec>().is_err(), "{bad}");
        }
        let t: TieSpec = "line2.mcap=10,200,980123.5".parse().expect("tie");
        assert!(t.applies_to(std::path::Path::new("/d/line2.mcap")));
        assert!(!t.applies_to(std::path::Path::new("/d/line1.mcap")));
        let t: TieSpec = "line2=10,200,980123.5".parse().expect("tie");
        assert!(t.applies_to(std::path::Path::new("line2.mcap")));
    }
}
