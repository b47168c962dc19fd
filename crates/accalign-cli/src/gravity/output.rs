//! What `accalign gravity` writes: the profile as CSV with a header of `#` comments (the
//! filter, the lag, the ties, the noise), the summary JSON, the `/accalign/gravity` channel
//! (`accalign_msgs/msg/Gravity`, CDR) and the crossover table. Every file is written to a
//! temporary file and renamed on success.

use std::io::Write;
use std::path::Path;

use accalign_core::gravity::MPS2_TO_MGAL;
use serde::Serialize;

use super::crossover::Network;
use super::filter::Filter;
use super::profile::NoiseModel;
use super::series::Source;
use super::ties::Drift;
use super::{Gravity, LagSource, interior_stats};
use crate::error::{Error, Result};
use crate::msg::accalign::Gravity as GravityMsg;
use crate::msg::ros::{Header, RosMessage, Time};
use crate::output::channels::ros_channel;
use crate::output::{AtomicOutput, write_error};
use crate::replay::output::{OutputCompression, write_options};

/// Topic of the profile in an MCAP.
pub const GRAVITY_TOPIC: &str = "/accalign/gravity";

/// Columns of the profile CSV, in order.
pub const COLUMNS: [&str; 17] = [
    "time_s",
    "time_unix_s",
    "latitude_deg",
    "longitude_deg",
    "height_m",
    "distance_km",
    "f_up_mgal",
    "d_mgal",
    "hddot_mgal",
    "eotvos_mgal",
    "normal_gravity_mgal",
    "disturbance_mgal",
    "disturbance_raw_mgal",
    "sigma_mgal",
    "edge",
    "gap",
    "speed_mps",
];

/// The filter as the summary states it.
#[derive(Clone, Debug, Serialize)]
pub struct FilterReport {
    /// As given (`gaussian:60s:6`, `butterworth:4:0.01Hz`).
    pub spec: String,
    /// `gaussian` or `butterworth`.
    pub kind: &'static str,
    /// The Gaussian's σ (s).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sigma_s: Option<f64>,
    /// The Gaussian's cut (σ).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cut_sigma: Option<f64>,
    /// The Butterworth's order.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub order: Option<u32>,
    /// The Butterworth's cutoff (Hz).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cutoff_hz: Option<f64>,
    /// The frequency where the response is one half (Hz).
    pub half_power_hz: f64,
    /// Reach to either side (s); epochs this close to an end are flagged `edge`.
    pub half_span_s: f64,
}

impl FilterReport {
    fn of(f: &Filter, half_span_s: f64) -> Self {
        let mut r = Self {
            spec: f.to_string(),
            kind: "gaussian",
            sigma_s: None,
            cut_sigma: None,
            order: None,
            cutoff_hz: None,
            half_power_hz: 0.0,
            half_span_s,
        };
        match *f {
            Filter::Gaussian { sigma_s, cut } => {
                r.sigma_s = Some(sigma_s);
                r.cut_sigma = Some(cut);
                // exp(−2π²σ²f²) = 1/2.
                r.half_power_hz =
                    (std::f64::consts::LN_2 / 2.0).sqrt() / (std::f64::consts::PI * sigma_s);
            }
            Filter::Butterworth { order, cutoff_hz } => {
                r.kind = "butterworth";
                r.order = Some(order);
                r.cutoff_hz = Some(cutoff_hz);
                r.half_power_hz = cutoff_hz;
            }
        }
        r
    }
}

/// The summary JSON of one profile.
#[derive(Clone, Debug, Serialize)]
pub struct Summary<'a> {
    /// Tool version.
    pub accalign_version: &'static str,
    /// The log.
    pub input: &'a str,
    /// `imu` or the gravimeter's topic.
    pub measurement: String,
    /// The filter.
    pub filter: FilterReport,
    /// Epoch rate (Hz).
    pub rate_hz: f64,
    /// The lag.
    pub lag: &'a LagSource,
    /// Ties and drift.
    pub drift: &'a Drift,
    /// The noise the 1-sigma comes from.
    pub noise: &'a NoiseModel,
    /// Lever arm (m, IMU message axes).
    pub lever_arm_m: [f64; 3],
    /// Epochs written.
    pub epochs: usize,
    /// Epochs away from the edges.
    pub interior_epochs: usize,
    /// Mean disturbance over the interior (mGal).
    pub mean_disturbance_mgal: f64,
    /// RMS of the predicted 1-sigma over the interior (mGal).
    pub rms_sigma_mgal: f64,
    /// Warnings.
    pub warnings: &'a [String],
}

fn measurement_name(m: &Source) -> String {
    match m {
        Source::Imu => "imu".to_owned(),
        Source::Gravimeter { topic, units, .. } => {
            format!("{topic} ({})", accalign_core::names::Named::name(*units))
        }
    }
}

/// The summary of `g`.
pub fn summary(g: &Gravity) -> Summary<'_> {
    let (mean, sigma, interior) = interior_stats(&g.profile);
    Summary {
        accalign_version: env!("CARGO_PKG_VERSION"),
        input: &g.input,
        measurement: measurement_name(&g.measurement),
        filter: FilterReport::of(&g.filter, g.filter_half_span_s),
        rate_hz: g.rate_hz,
        lag: &g.lag,
        drift: &g.drift,
        noise: &g.noise,
        lever_arm_m: g.lever_arm_m,
        epochs: g.profile.t_s.len(),
        interior_epochs: interior,
        mean_disturbance_mgal: mean,
        rms_sigma_mgal: sigma,
        warnings: &g.warnings,
    }
}

fn header_lines(g: &Gravity) -> Vec<String> {
    let f = FilterReport::of(&g.filter, g.filter_half_span_s);
    let filter = match g.filter {
        Filter::Gaussian { sigma_s, cut } => format!(
            "gaussian, sigma {sigma_s} s, kernel cut at +-{cut} sigma (+-{:.0} s), response exp(-2 pi^2 sigma^2 f^2), one half at {:.5} Hz",
            sigma_s * cut,
            f.half_power_hz
        ),
        Filter::Butterworth { order, cutoff_hz } => format!(
            "butterworth, order {order}, cutoff {cutoff_hz} Hz, forward and backward (zero phase), response 1/(1+(f/fc)^{}), reach +-{:.0} s",
            2 * order,
            g.filter_half_span_s
        ),
    };
    let lag = match g.lag {
        LagSource::Estimated(r) => format!(
            "{:.4} s +- {:.4} s (estimated, correlation {:.3}, gain {:.4})",
            r.lag_s, r.sigma_s, r.correlation, r.gain
        ),
        LagSource::Given { lag_s } => format!("{lag_s} s (given)"),
        LagSource::None => "0 (not estimated)".to_owned(),
    };
    let mut lines = vec![
        format!("accalign gravity {}", env!("CARGO_PKG_VERSION")),
        format!("input: {}", g.input),
        format!("measurement: {}", measurement_name(&g.measurement)),
        format!("filter: {filter}"),
        format!("epochs: {} Hz, block means of the samples", g.rate_hz),
        format!("lag: {lag}"),
        format!(
            "drift: {:+.4} mGal/h +- {:.4}, offset {:+.3} mGal at t = {:.1} s",
            g.drift.drift_mgal_per_h,
            g.drift.drift_sigma_mgal_per_h,
            g.drift.offset_mgal,
            g.drift.reference_s
        ),
    ];
    for t in &g.drift.ties {
        lines.push(format!(
            "tie: {:.1}..{:.1} s, gravity {:.3} mGal ({}), reading {:.3} mGal over {} samples, residual {:+.3} mGal",
            t.start_s, t.end_s, t.gravity_mgal, t.source, t.reading_mgal, t.readings, t.residual_mgal
        ));
    }
    let n = &g.noise;
    let (what, unit, s) = if n.derivative_of == "velocity" {
        ("velocity", "m/s", n.velocity_sigma_mps)
    } else {
        ("position", "m", n.position_sigma_m)
    };
    lines.push(format!(
        "noise: measurement {:.4} mGal per {:.3} s reading; navigation {what} N {:.4} E {:.4} D {:.4} {unit} per {:.3} s epoch ({})",
        n.measurement_sigma_mps2 * MPS2_TO_MGAL,
        n.measurement_interval_s,
        s[0],
        s[1],
        s[2],
        n.navigation_interval_s,
        n.navigation_source
    ));
    lines.push("disturbance_mgal = f_up_mgal - d_mgal - normal_gravity_mgal, every term filtered; time_s from the log's first message; edge = 1 within the filter's reach of an end or a gap".to_owned());
    lines
}

fn csv_error(path: &Path) -> impl Fn(csv::Error) -> Error + '_ {
    move |e| Error::cant_create(format!("{}: {e}", path.display()))
}

/// Writes the profile CSV to `path` atomically.
pub fn write_csv(g: &Gravity, path: &Path, force: bool) -> Result<()> {
    let out = AtomicOutput::create(path, force)?;
    {
        let mut w = out.writer()?;
        let io = |e: std::io::Error| Error::cant_create(format!("{}: {e}", path.display()));
        let warnings = g.warnings.iter().map(|w| format!("warning: {w}"));
        for line in header_lines(g).into_iter().chain(warnings) {
            writeln!(w, "# {line}").map_err(io)?;
        }
        let mut c = csv::Writer::from_writer(&mut w);
        c.write_record(COLUMNS).map_err(csv_error(path))?;
        let p = &g.profile;
        let t0 = g.t0_ns as f64 * 1e-9;
        for i in 0..p.t_s.len() {
            let num = |x: f64| format!("{x:.6}");
            c.write_record([
                format!("{:.3}", p.t_s[i]),
                format!("{:.3}", t0 + p.t_s[i]),
                format!("{:.9}", p.lat_deg[i]),
                format!("{:.9}", p.lon_deg[i]),
                format!("{:.3}", p.h_m[i]),
                num(p.distance_km[i]),
                num(p.f_up_mgal[i]),
                num(p.d_mgal[i]),
                num(p.hddot_mgal[i]),
                num(p.eotvos_mgal[i]),
                num(p.gamma_mgal[i]),
                num(p.disturbance_mgal[i]),
                num(p.disturbance_raw_mgal[i]),
                num(p.sigma_mgal[i]),
                u8::from(p.edge[i]).to_string(),
                u8::from(p.gap[i]).to_string(),
                format!("{:.3}", p.v_ne_mps[i][0].hypot(p.v_ne_mps[i][1])),
            ])
            .map_err(csv_error(path))?;
        }
        c.flush().map_err(io)?;
        drop(c);
        w.flush().map_err(io)?;
    }
    out.commit(force)
}

/// Writes the summary JSON to `path` atomically.
pub fn write_json<T: Serialize>(value: &T, path: &Path, force: bool) -> Result<()> {
    let out = AtomicOutput::create(path, force)?;
    let mut text = serde_json::to_string_pretty(value)
        .map_err(|e| Error::internal(format!("summary JSON: {e}")))?;
    text.push('\n');
    out.file()
        .write_all(text.as_bytes())
        .map_err(|e| Error::cant_create(format!("{}: {e}", path.display())))?;
    out.commit(force)
}

/// Writes the profile as `/accalign/gravity` messages to the MCAP `path` atomically.
pub fn write_mcap(g: &Gravity, path: &Path, force: bool) -> Result<()> {
    let out = AtomicOutput::create(path, force)?;
    let mut mcap = write_options(OutputCompression::Zstd)
        .create(out.writer()?)
        .map_err(write_error)?;
    let channel = ros_channel::<GravityMsg, _>(&mut mcap, GRAVITY_TOPIC)?;
    let p = &g.profile;
    for i in 0..p.t_s.len() {
        let t_ns = g
            .t0_ns
            .saturating_add_signed((p.t_s[i] * 1e9).round() as i64);
        let msg = GravityMsg {
            header: Header {
                stamp: Time::from_ns(t_ns),
                frame_id: g.frame_id.clone(),
            },
            latitude_deg: p.lat_deg[i],
            longitude_deg: p.lon_deg[i],
            height_m: p.h_m[i],
            distance_km: p.distance_km[i],
            f_up_mgal: p.f_up_mgal[i],
            d_mgal: p.d_mgal[i],
            hddot_mgal: p.hddot_mgal[i],
            eotvos_mgal: p.eotvos_mgal[i],
            normal_gravity_mgal: p.gamma_mgal[i],
            disturbance_mgal: p.disturbance_mgal[i],
            disturbance_raw_mgal: p.disturbance_raw_mgal[i],
            sigma_mgal: p.sigma_mgal[i],
            edge: p.edge[i],
        };
        let data = msg
            .encode()
            .map_err(|e| Error::internal(format!("encoding a gravity message: {e}")))?;
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: i as u32,
            log_time: t_ns,
            publish_time: t_ns,
        };
        mcap.write_to_known_channel(&header, &data)
            .map_err(write_error)?;
    }
    mcap.finish().map_err(write_error)?;
    drop(mcap);
    out.commit(force)
}

/// Writes the crossovers as CSV to `path` atomically.
pub fn write_crossovers(net: &Network, path: &Path, force: bool) -> Result<()> {
    let out = AtomicOutput::create(path, force)?;
    {
        let mut w = out.writer()?;
        let io = |e: std::io::Error| Error::cant_create(format!("{}: {e}", path.display()));
        writeln!(
            w,
            "# accalign gravity --crossovers {}: {} crossings of {} lines, RMS {:.3} mGal, after the line biases {:.3} mGal",
            env!("CARGO_PKG_VERSION"),
            net.crossings.len(),
            net.lines.len(),
            net.rms_mgal,
            net.rms_adjusted_mgal
        )
        .map_err(io)?;
        let mut c = csv::Writer::from_writer(&mut w);
        c.write_record([
            "line_a",
            "line_b",
            "latitude_deg",
            "longitude_deg",
            "time_a_s",
            "time_b_s",
            "disturbance_a_mgal",
            "disturbance_b_mgal",
            "sigma_a_mgal",
            "sigma_b_mgal",
            "difference_mgal",
            "adjusted_mgal",
        ])
        .map_err(csv_error(path))?;
        for x in &net.crossings {
            c.write_record([
                x.line_a.clone(),
                x.line_b.clone(),
                format!("{:.9}", x.position_deg[0]),
                format!("{:.9}", x.position_deg[1]),
                format!("{:.3}", x.t_s[0]),
                format!("{:.3}", x.t_s[1]),
                format!("{:.6}", x.disturbance_mgal[0]),
                format!("{:.6}", x.disturbance_mgal[1]),
                format!("{:.6}", x.sigma_mgal[0]),
                format!("{:.6}", x.sigma_mgal[1]),
                format!("{:.6}", x.difference_mgal),
                format!("{:.6}", x.adjusted_mgal),
            ])
            .map_err(csv_error(path))?;
        }
        c.flush().map_err(io)?;
        drop(c);
        w.flush().map_err(io)?;
    }
    out.commit(force)
}

/// The text report of one profile (stdout).
pub fn text(g: &Gravity) -> String {
    let (mean, sigma, interior) = interior_stats(&g.profile);
    let mut s = String::new();
    for line in header_lines(g) {
        s.push_str(&line);
        s.push('\n');
    }
    s.push_str(&format!(
        "profile: {} epochs, {interior} away from the edges: mean disturbance {mean:+.3} mGal, predicted 1-sigma {sigma:.3} mGal (RMS)\n",
        g.profile.t_s.len()
    ));
    s
}

/// The text report of a crossover network (stdout).
pub fn network_text(net: &Network) -> String {
    let mut s = format!(
        "crossovers: {} crossings of {} lines: RMS {:.3} mGal, after a bias per line {:.3} mGal\n",
        net.crossings.len(),
        net.lines.len(),
        net.rms_mgal,
        net.rms_adjusted_mgal
    );
    for (l, b) in net.lines.iter().zip(&net.line_bias_mgal) {
        s.push_str(&format!(
            "  {:<24} {:>7.1}..{:<7.1} s  course {:5.1}°  bias {:+.3} mGal\n",
            l.name, l.span_s[0], l.span_s[1], l.course_deg, b
        ));
    }
    s
}
