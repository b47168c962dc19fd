//! The profile: the replay's samples averaged into epochs, every term filtered alike, the
//! disturbance `δg = f_up − D − γ` and its predicted 1-sigma (theory §15.2, §15.7).

use accalign_core::WGS84;
use accalign_core::frames::Vector;
use accalign_core::gravity::MPS2_TO_MGAL;
use accalign_core::motion::{NavState, eotvos_exact_mps2, radii_at_height_m};

use super::filter::{Filter, NoiseIntegrals};
use super::ties::Drift;

/// Per-sample inputs of the profile, all on the IMU's grid.
#[derive(Clone, Copy, Debug)]
pub struct Samples<'a> {
    /// Times (s from the first message).
    pub t_s: &'a [f64],
    /// Latitude, longitude (rad).
    pub lat_rad: &'a [f64],
    /// Longitude (rad).
    pub lon_rad: &'a [f64],
    /// Height of the sensor (m).
    pub h_m: &'a [f64],
    /// North and east velocity (m/s).
    pub v_ne_mps: &'a [[f64; 2]],
    /// The measurement at the sample's time, lag applied, ties not yet (m/s²); NaN: none.
    pub measurement_mps2: &'a [f64],
    /// D of the sensor (m/s²).
    pub d_mps2: &'a [f64],
    /// Eötvös E (m/s²).
    pub eotvos_mps2: &'a [f64],
    /// γ (m/s²).
    pub gamma_mps2: &'a [f64],
}

/// The white noises the prediction propagates (per sample at their own interval).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct NoiseModel {
    /// The measurement's white noise per reading (m/s²).
    pub measurement_sigma_mps2: f64,
    /// Its reading interval (s).
    pub measurement_interval_s: f64,
    /// What the replay differentiates for the motion: `"velocity"` (a velocity channel) or
    /// `"position"` (the fixes).
    pub derivative_of: &'static str,
    /// Navigation velocity noise per epoch, north, east, down (m/s); 0 without a velocity
    /// channel.
    pub velocity_sigma_mps: [f64; 3],
    /// Navigation position noise per epoch, north, east, down (m).
    pub position_sigma_m: [f64; 3],
    /// The interval of the epochs differentiated (s).
    pub navigation_interval_s: f64,
    /// `"estimated"` (third differences of the log's own series) or `"given"` (--nav-sigma,
    /// velocity noise).
    pub navigation_source: &'static str,
}

/// The profile's columns, one row per epoch.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Columns {
    /// Epoch time (s from the first message): the mean time of its samples.
    pub t_s: Vec<f64>,
    /// Latitude (deg).
    pub lat_deg: Vec<f64>,
    /// Longitude (deg).
    pub lon_deg: Vec<f64>,
    /// Height (m).
    pub h_m: Vec<f64>,
    /// Distance along the track from the first epoch (km).
    pub distance_km: Vec<f64>,
    /// North and east velocity (m/s), unfiltered.
    pub v_ne_mps: Vec<[f64; 2]>,
    /// Filtered measurement, ties removed, `f_up` (mGal).
    pub f_up_mgal: Vec<f64>,
    /// Filtered D = ḧ − E (mGal).
    pub d_mgal: Vec<f64>,
    /// Filtered vertical acceleration ḧ = D + E (mGal).
    pub hddot_mgal: Vec<f64>,
    /// Filtered Eötvös correction E (mGal).
    pub eotvos_mgal: Vec<f64>,
    /// Filtered normal gravity γ (mGal).
    pub gamma_mgal: Vec<f64>,
    /// The free-air disturbance, `f_up − D − γ` filtered (mGal).
    pub disturbance_mgal: Vec<f64>,
    /// The same unfiltered (mGal).
    pub disturbance_raw_mgal: Vec<f64>,
    /// Predicted 1-sigma of the filtered disturbance (mGal).
    pub sigma_mgal: Vec<f64>,
    /// Within the filter's reach of an end, or of an epoch without measurement.
    pub edge: Vec<bool>,
    /// Epochs that held no measurement (filled by interpolation before filtering).
    pub gap: Vec<bool>,
}

/// Block means of every column over epochs of `1/rate` s.
#[derive(Debug, Default)]
struct Blocks {
    t: Vec<f64>,
    lat: Vec<f64>,
    lon: Vec<f64>,
    h: Vec<f64>,
    vn: Vec<f64>,
    ve: Vec<f64>,
    m: Vec<f64>,
    d: Vec<f64>,
    e: Vec<f64>,
    g: Vec<f64>,
    gap: Vec<bool>,
}

fn block_means(s: &Samples<'_>, drift: &Drift, rate_hz: f64) -> Blocks {
    let mut b = Blocks::default();
    let Some(&t0) = s.t_s.first() else {
        return b;
    };
    let mut i = 0;
    let n = s.t_s.len();
    while i < n {
        let k = ((s.t_s[i] - t0) * rate_hz).floor();
        let end = t0 + (k + 1.0) / rate_hz;
        // At least sample i, whatever the rounding of `end`.
        let j = (i + s.t_s[i..].partition_point(|&t| t < end)).max(i + 1);
        let valid: Vec<usize> = (i..j)
            .filter(|&q| s.measurement_mps2[q].is_finite())
            .collect();
        let rows: Vec<usize> = if valid.is_empty() {
            (i..j).collect()
        } else {
            valid.clone()
        };
        let mean =
            |x: &dyn Fn(usize) -> f64| rows.iter().map(|&q| x(q)).sum::<f64>() / rows.len() as f64;
        b.t.push(mean(&|q| s.t_s[q]));
        b.lat.push(mean(&|q| s.lat_rad[q]));
        b.lon.push(mean(&|q| s.lon_rad[q]));
        b.h.push(mean(&|q| s.h_m[q]));
        b.vn.push(mean(&|q| s.v_ne_mps[q][0]));
        b.ve.push(mean(&|q| s.v_ne_mps[q][1]));
        b.d.push(mean(&|q| s.d_mps2[q]));
        b.e.push(mean(&|q| s.eotvos_mps2[q]));
        b.g.push(mean(&|q| s.gamma_mps2[q]));
        b.gap.push(valid.is_empty());
        b.m.push(if valid.is_empty() {
            f64::NAN
        } else {
            mean(&|q| s.measurement_mps2[q] - drift.offset_mps2(s.t_s[q]))
        });
        i = j;
    }
    fill_gaps(&mut b.m);
    b
}

/// Replaces NaN runs by linear interpolation between their neighbours (the nearest value at
/// the ends).
fn fill_gaps(x: &mut [f64]) {
    let known: Vec<usize> = (0..x.len()).filter(|&i| x[i].is_finite()).collect();
    let (Some(&first), Some(&last)) = (known.first(), known.last()) else {
        return;
    };
    for i in 0..first {
        x[i] = x[first];
    }
    for i in last + 1..x.len() {
        x[i] = x[last];
    }
    for w in known.windows(2) {
        let (a, b) = (w[0], w[1]);
        for i in a + 1..b {
            x[i] = x[a] + (x[b] - x[a]) * (i - a) as f64 / (b - a) as f64;
        }
    }
}

/// Along-track distance (km) from the first point.
fn distances_km(lat: &[f64], lon: &[f64], h: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(lat.len());
    let mut total = 0.0;
    for i in 0..lat.len() {
        if i > 0 {
            let (m, n) = radii_at_height_m(&WGS84, lat[i], h[i]);
            let dn = (lat[i] - lat[i - 1]) * m;
            let de = (lon[i] - lon[i - 1]) * n * lat[i].cos();
            total += dn.hypot(de);
        }
        out.push(total * 1e-3);
    }
    out
}

/// `∂E/∂v_N`, `∂E/∂v_E` (1/s) at an epoch, by central differences of the exact Eötvös term.
fn eotvos_partials(lat: f64, h: f64, vn: f64, ve: f64) -> [f64; 2] {
    let e = |vn: f64, ve: f64| {
        eotvos_exact_mps2(
            &WGS84,
            &NavState {
                lat_rad: lat,
                h_m: h,
                v_ned_mps: Vector::new(vn, ve, 0.0),
                ..NavState::default()
            },
        )
    };
    let d = 0.01;
    [
        (e(vn + d, ve) - e(vn - d, ve)) / (2.0 * d),
        (e(vn, ve + d) - e(vn, ve - d)) / (2.0 * d),
    ]
}

/// The predicted variance of the filtered disturbance (m/s²)², without the ties' part:
/// measurement noise `σ_m² Δt_m ∫w²`; from a velocity channel, vertical velocity noise
/// through the derivative `σ_vD² Δt ∫w′²` and horizontal velocity noise through the Eötvös
/// term `(∂E/∂v)² σ_v² Δt ∫w²`; from fixes, height noise through the second derivative
/// `σ_hD² Δt ∫w″²` and horizontal position noise through the first, `(∂E/∂v)² σ_p² Δt ∫w′²`.
fn variance(noise: &NoiseModel, k: &NoiseIntegrals, de: [f64; 2]) -> f64 {
    let dt = noise.navigation_interval_s;
    let measurement =
        noise.measurement_sigma_mps2.powi(2) * noise.measurement_interval_s * k.w2_per_s;
    let (vertical, horizontal) = if noise.derivative_of == "velocity" {
        let [sn, se, sd] = noise.velocity_sigma_mps;
        (
            sd * sd * k.dw2_per_s3,
            ((de[0] * sn).powi(2) + (de[1] * se).powi(2)) * k.w2_per_s,
        )
    } else {
        let [sn, se, sd] = noise.position_sigma_m;
        (
            sd * sd * k.ddw2_per_s5,
            ((de[0] * sn).powi(2) + (de[1] * se).powi(2)) * k.dw2_per_s3,
        )
    };
    measurement + (vertical + horizontal) * dt
}

/// Builds the profile at `rate_hz` epochs with `filter`.
pub fn build(
    s: &Samples<'_>,
    drift: &Drift,
    filter: &Filter,
    rate_hz: f64,
    noise: &NoiseModel,
) -> Columns {
    let b = block_means(s, drift, rate_hz);
    let f = |x: &[f64]| filter.apply(x, rate_hz);
    let (mf, df, ef, gf) = (f(&b.m), f(&b.d), f(&b.e), f(&b.g));
    let mgal = |x: f64| x * MPS2_TO_MGAL;
    let k = filter.noise_integrals(rate_hz);
    let reach = filter.half_span_s(rate_hz);
    let n = b.t.len();
    let (t_first, t_last) = (
        b.t.first().copied().unwrap_or(0.0),
        b.t.last().copied().unwrap_or(0.0),
    );
    let gaps: Vec<f64> = (0..n).filter(|&i| b.gap[i]).map(|i| b.t[i]).collect();
    let near_gap = |t: f64| {
        let j = gaps.partition_point(|&g| g < t - reach);
        gaps.get(j).is_some_and(|&g| g <= t + reach)
    };
    let mut c = Columns {
        t_s: b.t.clone(),
        lat_deg: b.lat.iter().map(|v| v.to_degrees()).collect(),
        lon_deg: b.lon.iter().map(|v| v.to_degrees()).collect(),
        h_m: b.h.clone(),
        distance_km: distances_km(&b.lat, &b.lon, &b.h),
        v_ne_mps: b.vn.iter().zip(&b.ve).map(|(n, e)| [*n, *e]).collect(),
        gap: b.gap.clone(),
        ..Columns::default()
    };
    for i in 0..n {
        c.f_up_mgal.push(mgal(mf[i]));
        c.d_mgal.push(mgal(df[i]));
        c.eotvos_mgal.push(mgal(ef[i]));
        c.hddot_mgal.push(mgal(df[i] + ef[i]));
        c.gamma_mgal.push(mgal(gf[i]));
        c.disturbance_mgal.push(mgal(mf[i] - df[i] - gf[i]));
        c.disturbance_raw_mgal.push(if b.gap[i] {
            f64::NAN
        } else {
            mgal(b.m[i] - b.d[i] - b.g[i])
        });
        let de = eotvos_partials(b.lat[i], b.h[i], b.vn[i], b.ve[i]);
        let var = variance(noise, &k, de) + drift.sigma_mps2(b.t[i]).powi(2);
        c.sigma_mgal.push(mgal(var.sqrt()));
        let t = b.t[i];
        c.edge
            .push(t - t_first < reach || t_last - t < reach || near_gap(t));
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaps_are_filled_linearly() {
        let mut x = [f64::NAN, 1.0, f64::NAN, f64::NAN, 4.0, f64::NAN];
        fill_gaps(&mut x);
        assert_eq!(x, [1.0, 1.0, 2.0, 3.0, 4.0, 4.0]);
    }

    #[test]
    fn eotvos_partial_east_is_two_omega_cos_phi_plus_two_v_over_r() {
        let lat = 46f64.to_radians();
        let [_, de] = eotvos_partials(lat, 0.0, 0.0, 70.0);
        let (_, n) = radii_at_height_m(&WGS84, lat, 0.0);
        let expected = 2.0 * 7.292_115e-5 * lat.cos() + 2.0 * 70.0 / n;
        assert!((de / expected - 1.0).abs() < 1e-3, "{de} {expected}");
    }
}
