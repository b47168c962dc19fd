//! The white noise of a series from the series itself (theory §15.7): the third difference
//! `x_{i+1} − 3 x_i + 3 x_{i−1} − x_{i−2}` of white noise of σ has variance 20 σ², while a
//! signal smooth at the sampling rate (a period P ≫ Δt) leaves `(2π Δt / P)³` of its
//! amplitude. The spread is taken robustly, 1.4826 × the median absolute third difference,
//! so that rare jumps (a turn's onset, a spike) do not count as noise.

/// σ of the white noise of `x` (same unit as `x`); none with fewer than 20 values.
pub fn white_sigma(x: &[f64]) -> Option<f64> {
    if x.len() < 20 {
        return None;
    }
    let mut d: Vec<f64> = x
        .windows(4)
        .map(|w| (w[3] - 3.0 * w[2] + 3.0 * w[1] - w[0]).abs())
        .filter(|v| v.is_finite())
        .collect();
    if d.is_empty() {
        return None;
    }
    let mid = d.len() / 2;
    let (_, median, _) = d.select_nth_unstable_by(mid, f64::total_cmp);
    Some(1.482_6 * *median / 20f64.sqrt())
}

/// The median spacing of increasing times `t` (s); none with fewer than two.
pub fn median_interval_s(t: &[f64]) -> Option<f64> {
    let mut d: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    if d.is_empty() {
        return None;
    }
    let mid = d.len() / 2;
    let (_, median, _) = d.select_nth_unstable_by(mid, f64::total_cmp);
    Some(*median)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use rand_distr::StandardNormal;

    #[test]
    fn recovers_white_noise_under_a_smooth_signal() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let x: Vec<f64> = (0..50_000)
            .map(|i| {
                let t = f64::from(i) * 0.1;
                let w: f64 = rng.sample(StandardNormal);
                30.0 * (2.0 * std::f64::consts::PI * t / 15.0).sin() + 0.5 * w
            })
            .collect();
        let s = white_sigma(&x).expect("sigma");
        assert!((s / 0.5 - 1.0).abs() < 0.03, "{s}");
    }
}
