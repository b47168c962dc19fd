//! The campaign's table and its fusion (theory §14): the records sorted by path, grouped, the
//! misalignment (and, with a shared bias, the bias) of each group fused from its logs'
//! covariances, every log tested against the others of its group, and the CSV of it all.

use std::collections::BTreeMap;
use std::path::Path;

use accalign_core::fusion::{CHI2_99, Consistency, Contribution, FUSED_STATES, Fusion};
use serde::{Deserialize, Serialize};

use super::record::{LogEstimate, LogRecord};
use crate::error::{Error, Result};

/// How the logs are grouped into installations.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum GroupBy {
    /// One installation.
    All,
    /// By the name of the directory `n` levels above the log (1: its own directory).
    Dir(usize),
    /// By the IMU messages' `frame_id`.
    Frame,
    /// By the value of a metadata key `NAME.KEY` (e.g. `accalign.simulate.scenario`).
    Metadata(String),
}

impl GroupBy {
    /// Parses `all`, `dir:N`, `frame` or `metadata:NAME.KEY`.
    pub fn parse(s: &str) -> std::result::Result<Self, String> {
        if let Some(key) = s.strip_prefix("metadata:").filter(|k| !k.is_empty()) {
            return Ok(Self::Metadata(key.to_owned()));
        }
        match s {
            "all" => Ok(Self::All),
            "frame" => Ok(Self::Frame),
            _ => s
                .strip_prefix("dir:")
                .and_then(|n| n.parse::<usize>().ok())
                .filter(|&n| n >= 1)
                .map(Self::Dir)
                .ok_or_else(|| {
                    format!("expected all, frame, dir:N (N ≥ 1) or metadata:NAME.KEY, got '{s}'")
                }),
        }
    }

    /// The group of `r`.
    fn key(&self, r: &LogRecord) -> String {
        match self {
            Self::All => "all".into(),
            Self::Dir(n) => Path::new(&r.path)
                .ancestors()
                .nth(*n)
                .and_then(|d| d.file_name())
                .map_or_else(|| ".".into(), |d| d.to_string_lossy().into_owned()),
            Self::Frame => r
                .estimate
                .as_ref()
                .and_then(|e| e.imu_frame_id.clone())
                .unwrap_or_default(),
            Self::Metadata(key) => r.metadata.get(key).cloned().unwrap_or_default(),
        }
    }
}

/// What `--fuse` combines.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FuseOptions {
    /// A bias per log (biases change between power cycles): only the misalignment is shared.
    pub per_log_bias: bool,
    /// The installations.
    pub group_by: GroupBy,
}

/// A log against the others of its group.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LogConsistency {
    /// χ² of the deviation with the covariance of both.
    pub chi2: f64,
    /// States compared.
    pub dof: usize,
    /// Beyond the 99 % quantile.
    pub flagged: bool,
    /// Part of the group's fused estimate (false: excluded as inconsistent).
    pub fused: bool,
    /// Misalignment of the log minus that of the others, per axis (°).
    pub deviation_deg: [f64; 3],
    /// The angle of that deviation (°).
    pub angle_deg: f64,
}

/// A row of the table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// The log's record.
    #[serde(flatten)]
    pub record: LogRecord,
    /// Its group.
    pub group: String,
    /// Its test against the others of its group, when fused.
    pub consistency: Option<LogConsistency>,
}

/// The fused estimate of a group.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GroupFusion {
    /// The group.
    pub group: String,
    /// Logs fused (those that succeeded and were not excluded as inconsistent).
    pub logs: u32,
    /// Misalignment (rad, the input's axes); null where no log observes it.
    pub misalignment_rad: [Option<f64>; 3],
    /// Its 1-sigma.
    pub misalignment_sigma_rad: [Option<f64>; 3],
    /// Bias (m/s²), with a shared bias only.
    pub bias_mps2: Option<[Option<f64>; 3]>,
    /// Its 1-sigma.
    pub bias_sigma_mps2: Option<[Option<f64>; 3]>,
    /// Logs beyond the 99 % quantile against the others, by path: excluded from the fusion
    /// one at a time, the worst first, while more than two remain.
    pub inconsistent: Vec<String>,
    /// What limits the fusion (different nominal mountings or axes within the group).
    pub warnings: Vec<String>,
}

/// A campaign's table and fusion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Campaign {
    /// One row per log, sorted by path.
    pub rows: Vec<Row>,
    /// One fusion per group, sorted by group (empty without fusion).
    pub fused: Vec<GroupFusion>,
    /// The largest exit code of the logs (0 when all succeeded).
    pub exit_code: u8,
}

/// The table of `records` (in any order), fused per group with `fuse`.
pub fn tabulate(mut records: Vec<LogRecord>, fuse: Option<&FuseOptions>) -> Campaign {
    records.sort_by(|a, b| a.path.cmp(&b.path));
    let exit_code = records.iter().map(|r| r.exit_code).max().unwrap_or(0);
    let group_by = fuse.map_or(GroupBy::All, |f| f.group_by.clone());
    let mut rows: Vec<Row> = records
        .into_iter()
        .map(|record| Row {
            group: group_by.key(&record),
            record,
            consistency: None,
        })
        .collect();
    let mut fused = Vec::new();
    if let Some(f) = fuse {
        let mut groups: BTreeMap<String, Vec<usize>> = BTreeMap::new();
        for (i, r) in rows.iter().enumerate() {
            if r.record.estimate.is_some() {
                groups.entry(r.group.clone()).or_default().push(i);
            }
        }
        for (group, members) in groups {
            fused.push(fuse_group(&mut rows, group, &members, !f.per_log_bias));
        }
    }
    Campaign {
        rows,
        fused,
        exit_code,
    }
}

fn contribution(e: &LogEstimate, shared_bias: bool) -> Contribution {
    let x = core::array::from_fn(|i| {
        if i < 3 {
            e.bias_mps2[i]
        } else {
            e.misalignment_rad[i - 3]
        }
    });
    let sigma = core::array::from_fn(|i| {
        if i < 3 {
            e.bias_sigma_mps2[i]
        } else {
            e.misalignment_sigma_rad[i - 3]
        }
        .unwrap_or(f64::NAN)
    });
    let corr = e.correlation.map(|row| row.map(|c| c.unwrap_or(f64::NAN)));
    Contribution::new(x, sigma, corr, shared_bias)
}

/// Fuses the logs `members` of `group`: all of them, then without the most inconsistent one
/// while any is beyond the 99 % quantile (and more than two remain). Each log is tested
/// against the fusion of the others kept; the excluded are listed as inconsistent.
fn fuse_group(
    rows: &mut [Row],
    group: String,
    members: &[usize],
    shared_bias: bool,
) -> GroupFusion {
    let estimates: Vec<&LogEstimate> = members
        .iter()
        .filter_map(|&i| rows[i].record.estimate.as_ref())
        .collect();
    let warnings = group_warnings(&estimates);
    let parts: Vec<Contribution> = estimates
        .iter()
        .map(|e| contribution(e, shared_bias))
        .collect();
    let mut kept = vec![true; parts.len()];
    let (fusion, tests) = loop {
        let mut fusion = Fusion::default();
        parts
            .iter()
            .zip(&kept)
            .filter(|(_, k)| **k)
            .for_each(|(c, _)| fusion.add(c));
        let tests: Vec<Consistency> = parts
            .iter()
            .zip(&kept)
            .map(|(c, &k)| against_others(&fusion, c, k))
            .collect();
        let worst = (0..parts.len())
            .filter(|&i| kept[i] && tests[i].flagged)
            .max_by(|&a, &b| excess(&tests[a]).total_cmp(&excess(&tests[b])));
        match worst {
            Some(i) if fusion.logs() > 2 => kept[i] = false,
            _ => break (fusion, tests),
        }
    };
    let mut inconsistent = Vec::new();
    for ((&i, k), &keep) in members.iter().zip(&tests).zip(&kept) {
        if !keep || k.flagged {
            inconsistent.push(rows[i].record.path.clone());
        }
        rows[i].consistency = Some(LogConsistency {
            chi2: k.chi2,
            dof: k.dof,
            flagged: k.flagged,
            fused: keep,
            deviation_deg: core::array::from_fn(|a| k.deviation[3 + a].to_degrees()),
            angle_deg: k.misalignment_angle_rad().to_degrees(),
        });
    }
    let est = fusion.estimate();
    let finite = |v: f64| v.is_finite().then_some(v);
    let part = |v: &[f64; FUSED_STATES], at: usize| -> [Option<f64>; 3] {
        core::array::from_fn(|a| finite(v[at + a]))
    };
    GroupFusion {
        group,
        logs: fusion.logs(),
        misalignment_rad: part(&est.x, 3),
        misalignment_sigma_rad: part(&est.sigma, 3),
        bias_mps2: shared_bias.then(|| part(&est.x, 0)),
        bias_sigma_mps2: shared_bias.then(|| part(&est.sigma, 0)),
        inconsistent,
        warnings,
    }
}

/// The log `c` against the fusion of the others: `fusion` holds it when `inside`.
fn against_others(fusion: &Fusion, c: &Contribution, inside: bool) -> Consistency {
    if inside {
        fusion.consistency(c)
    } else {
        let mut with = *fusion;
        with.add(c);
        with.consistency(c)
    }
}

/// How far a test is beyond its 99 % quantile (a ratio, comparable across dof).
fn excess(k: &Consistency) -> f64 {
    k.chi2 / CHI2_99[k.dof.max(1) - 1]
}

/// Warnings for a group whose logs' misalignments are not relative to one mounting in one
/// set of axes.
fn group_warnings(estimates: &[&LogEstimate]) -> Vec<String> {
    let mut w = Vec::new();
    let Some(first) = estimates.first() else {
        return w;
    };
    let differ = |f: &dyn Fn(&LogEstimate) -> bool| estimates.iter().any(|e| f(e));
    if differ(&|e| e.mounting_deg != first.mounting_deg) {
        w.push(
            "the logs' nominal mountings differ: their misalignments are not relative to one \
             mounting (give one with --mounting)"
                .into(),
        );
    }
    if differ(&|e| e.sensor_axes != first.sensor_axes) {
        w.push("the logs' IMU axes differ (FLU and FRD)".into());
    }
    w
}

const COLUMNS: &[&str] = &[
    "path",
    "group",
    "exit_code",
    "error",
    "output",
    "duration_s",
    "imu_messages",
    "imu_compensated",
    "method",
    "mounting_source",
    "bias_x_mps2",
    "bias_y_mps2",
    "bias_z_mps2",
    "bias_x_sigma_mps2",
    "bias_y_sigma_mps2",
    "bias_z_sigma_mps2",
    "misalignment_x_deg",
    "misalignment_y_deg",
    "misalignment_z_deg",
    "misalignment_x_sigma_deg",
    "misalignment_y_sigma_deg",
    "misalignment_z_sigma_deg",
    "gyro_bias_x_degph",
    "gyro_bias_y_degph",
    "gyro_bias_z_degph",
    "gyro_bias_x_sigma_degph",
    "gyro_bias_y_sigma_degph",
    "gyro_bias_z_sigma_degph",
    "time_offset_s",
    "time_offset_sigma_s",
    "observable",
    "residual_x_mps2",
    "residual_y_mps2",
    "residual_z_mps2",
    "chi2",
    "dof",
    "fused",
    "inconsistent",
    "deviation_deg",
    "warnings",
];

/// Degrees per hour of 1 rad/s.
const DEGPH_PER_RADPS: f64 = 3600.0 * 180.0 / core::f64::consts::PI;

fn num(v: Option<f64>) -> String {
    v.filter(|v| v.is_finite())
        .map(|v| v.to_string())
        .unwrap_or_default()
}

fn nums(v: &[Option<f64>], scale: f64) -> impl Iterator<Item = String> + '_ {
    v.iter().map(move |x| num(x.map(|x| x * scale)))
}

fn observable_text(e: &LogEstimate) -> String {
    e.observable
        .iter()
        .map(|(k, o)| {
            let axes: String = ['x', 'y', 'z']
                .iter()
                .zip(o)
                .map(|(a, &ok)| if ok { *a } else { '-' })
                .collect();
            format!("{k}:{axes}")
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn cells(row: &Row) -> Vec<String> {
    let r = &row.record;
    let mut c = vec![
        r.path.clone(),
        row.group.clone(),
        r.exit_code.to_string(),
        r.error.clone().unwrap_or_default(),
        r.output.clone().unwrap_or_default(),
    ];
    let deg = 180.0 / core::f64::consts::PI;
    match &r.estimate {
        None => c.extend(std::iter::repeat_n(String::new(), 29)),
        Some(e) => {
            c.push(num(Some(e.duration_s)));
            c.push(e.imu_messages.to_string());
            c.push(e.imu_compensated.to_string());
            c.push(e.method.clone());
            c.push(e.mounting_source.clone());
            c.extend(nums(&e.bias_mps2.map(Some), 1.0));
            c.extend(nums(&e.bias_sigma_mps2, 1.0));
            c.extend(nums(&e.misalignment_rad.map(Some), deg));
            c.extend(nums(&e.misalignment_sigma_rad, deg));
            c.extend(nums(
                &e.gyro_bias_radps.map_or([None; 3], |g| g.map(Some)),
                DEGPH_PER_RADPS,
            ));
            c.extend(nums(
                &e.gyro_bias_sigma_radps.unwrap_or([None; 3]),
                DEGPH_PER_RADPS,
            ));
            c.push(num(e.time_offset_s));
            c.push(num(e.time_offset_sigma_s));
            c.push(observable_text(e));
            c.extend(nums(&e.residual_rms_mps2.map(Some), 1.0));
        }
    }
    match &row.consistency {
        None => c.extend(std::iter::repeat_n(String::new(), 5)),
        Some(k) => {
            c.push(num(Some(k.chi2)));
            c.push(k.dof.to_string());
            c.push(k.fused.to_string());
            c.push((k.flagged || !k.fused).to_string());
            c.push(num(Some(k.angle_deg)));
        }
    }
    let warnings = r.estimate.as_ref().map(|e| e.warnings.join("; "));
    c.push(warnings.unwrap_or_default());
    c
}

impl Campaign {
    /// The table as CSV: a header line, one row per log (conventions §5.9).
    pub fn csv(&self) -> Result<String> {
        let mut w = csv::Writer::from_writer(Vec::new());
        let fail = |e: csv::Error| Error::internal(format!("campaign table: {e}"));
        w.write_record(COLUMNS).map_err(fail)?;
        for row in &self.rows {
            w.write_record(cells(row)).map_err(fail)?;
        }
        let bytes = w
            .into_inner()
            .map_err(|e| Error::internal(format!("campaign table: {e}")))?;
        String::from_utf8(bytes).map_err(|e| Error::internal(e.to_string()))
    }
}

impl Campaign {
    /// The readable table printed on stdout: a line per log, a paragraph per fused group.
    pub fn text(&self) -> String {
        let mut t = String::new();
        for row in &self.rows {
            t.push_str(&row_text(row));
            t.push('\n');
        }
        for g in &self.fused {
            t.push_str(&fusion_text(g));
        }
        t
    }
}

fn degrees3(v: &[Option<f64>; 3]) -> String {
    let f = |x: &Option<f64>| x.map_or("—".into(), |x| format!("{:.4}", x.to_degrees()));
    format!("({}, {}, {})", f(&v[0]), f(&v[1]), f(&v[2]))
}

fn row_text(row: &Row) -> String {
    let r = &row.record;
    let Some(e) = &r.estimate else {
        let error = r.error.as_deref().unwrap_or("");
        return format!("exit {:>3}  {}  {error}", r.exit_code, r.path);
    };
    let mut line = format!(
        "ok        {}  μ {}° ± {}°",
        r.path,
        degrees3(&e.misalignment_rad.map(Some)),
        degrees3(&e.misalignment_sigma_rad)
    );
    if let Some(k) = row.consistency.as_ref().filter(|k| k.flagged) {
        line.push_str(&format!(
            "  INCONSISTENT: {:.3}° from the others (χ² {:.1}, {} dof)",
            k.angle_deg, k.chi2, k.dof
        ));
    }
    line
}

fn fusion_text(g: &GroupFusion) -> String {
    let mut t = format!(
        "fused {} ({} logs): μ {}° ± {}°\n",
        g.group,
        g.logs,
        degrees3(&g.misalignment_rad),
        degrees3(&g.misalignment_sigma_rad)
    );
    if let (Some(b), Some(s)) = (&g.bias_mps2, &g.bias_sigma_mps2) {
        let f = |x: &Option<f64>| x.map_or("—".into(), |x| format!("{x:.5}"));
        t.push_str(&format!(
            "  shared bias ({}, {}, {}) ± ({}, {}, {}) m/s²\n",
            f(&b[0]),
            f(&b[1]),
            f(&b[2]),
            f(&s[0]),
            f(&s[1]),
            f(&s[2])
        ));
    }
    for p in &g.inconsistent {
        t.push_str(&format!("  inconsistent at 99 %: {p}\n"));
    }
    for w in &g.warnings {
        t.push_str(&format!("  warning: {w}\n"));
    }
    t
}
