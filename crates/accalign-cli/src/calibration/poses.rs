//! Static poses: the static intervals of a session grouped by the direction of their mean
//! specific force. Intervals whose directions are within the merge angle are one pose (the
//! triad was put back the same way, or a pose was split by a disturbance); their statistics
//! are pooled.

use accalign_core::calibration_multi::Pose as SolverPose;
use accalign_core::frames::{Body, Vector};

use crate::statics::StaticInterval;

/// One static pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Pooled statistics of its intervals (`start_ns` of the first, `end_ns` of the last).
    pub stats: StaticInterval,
    /// Total duration of its intervals (s).
    pub duration_s: f64,
    /// Number of static intervals merged.
    pub intervals: usize,
}

/// Pooled mean and sample standard deviation of two groups `(n, mean, std)`.
fn pool(a: (u64, f64, f64), b: (u64, f64, f64)) -> (f64, f64) {
    let (na, nb) = (a.0 as f64, b.0 as f64);
    let n = na + nb;
    let mean = (na * a.1 + nb * b.1) / n;
    let d = a.1 - b.1;
    let ss =
        (na - 1.0).max(0.0) * a.2 * a.2 + (nb - 1.0).max(0.0) * b.2 * b.2 + d * d * na * nb / n;
    (mean, (ss / (n - 1.0).max(1.0)).sqrt())
}

impl Pose {
    /// A pose of one interval.
    pub fn from_interval(iv: &StaticInterval) -> Self {
        Self {
            stats: *iv,
            duration_s: iv.duration_s(),
            intervals: 1,
        }
    }

    /// Pools `iv` into this pose.
    pub fn merge(&mut self, iv: &StaticInterval) {
        let (a, b) = (self.stats, *iv);
        let axis = |i: usize| {
            pool(
                (a.samples, a.mean_f_mps2.to_array()[i], a.f_std_mps2[i]),
                (b.samples, b.mean_f_mps2.to_array()[i], b.f_std_mps2[i]),
            )
        };
        let f = [axis(0), axis(1), axis(2)];
        let norm = pool(
            (a.samples, a.mean_norm_f_mps2, a.norm_f_std_mps2),
            (b.samples, b.mean_norm_f_mps2, b.norm_f_std_mps2),
        );
        let n = (a.samples + b.samples) as f64;
        let w = |x: &Vector<Body>, y: &Vector<Body>| {
            (*x * a.samples as f64 + *y * b.samples as f64) * (1.0 / n)
        };
        self.stats = StaticInterval {
            start_ns: a.start_ns.min(b.start_ns),
            end_ns: a.end_ns.max(b.end_ns),
            samples: a.samples + b.samples,
            mean_f_mps2: Vector::new(f[0].0, f[1].0, f[2].0),
            f_std_mps2: [f[0].1, f[1].1, f[2].1],
            mean_norm_f_mps2: norm.0,
            norm_f_std_mps2: norm.1,
            mean_omega_radps: w(&a.mean_omega_radps, &b.mean_omega_radps),
        };
        self.duration_s += b.duration_s();
        self.intervals += 1;
    }

    /// Mean specific force (m/s², body FRD).
    pub fn mean_f_mps2(&self) -> Vector<Body> {
        self.stats.mean_f_mps2
    }

    /// Standard error (m/s²) of the mean reading of body axis `i` (0 x, 1 y, 2 z), white noise.
    pub fn axis_sigma_mps2(&self, i: usize) -> f64 {
        self.stats.f_std_mps2[i] / (self.stats.samples.max(1) as f64).sqrt()
    }

    /// The pose for the multi-position solver: mean reading and the standard error of `|f|`.
    pub fn for_solver(&self) -> SolverPose {
        SolverPose {
            mean_f_mps2: self.stats.mean_f_mps2,
            sigma_mps2: self.stats.f_norm_std_error_mps2(),
        }
    }

    /// Angle (rad) between this pose's mean specific force and `v`.
    pub fn angle_to_rad(&self, v: &Vector<Body>) -> f64 {
        let f = self.stats.mean_f_mps2;
        f.cross(v).norm().atan2(f.dot(v))
    }
}

/// Groups `intervals` into poses: each joins the first pose whose direction is within
/// `merge_angle_rad`, else starts a new one. Poses keep the order of their first interval.
pub fn group(intervals: &[StaticInterval], merge_angle_rad: f64) -> Vec<Pose> {
    let mut poses: Vec<Pose> = Vec::new();
    for iv in intervals {
        match poses
            .iter_mut()
            .find(|p| p.angle_to_rad(&iv.mean_f_mps2) <= merge_angle_rad)
        {
            Some(p) => p.merge(iv),
            None => poses.push(Pose::from_interval(iv)),
        }
    }
    poses
}

#[cfg(test)]
mod tests {
    use super::*;

    fn interval(start_s: u64, f: [f64; 3], samples: u64) -> StaticInterval {
        StaticInterval {
            start_ns: start_s * 1_000_000_000,
            end_ns: (start_s + samples / 100) * 1_000_000_000,
            samples,
            mean_f_mps2: Vector::new(f[0], f[1], f[2]),
            f_std_mps2: [0.01; 3],
            mean_norm_f_mps2: Vector::<Body>::new(f[0], f[1], f[2]).norm(),
            norm_f_std_mps2: 0.01,
            mean_omega_radps: Vector::zeros(),
        }
    }

    #[test]
    fn merges_alike_directions_and_pools() {
        let ivs = [
            interval(0, [0.0, 0.0, -9.8], 1000),
            interval(20, [9.8, 0.0, 0.0], 1000),
            interval(40, [0.001, 0.0, -9.8], 3000),
        ];
        let poses = group(&ivs, 1f64.to_radians());
        assert_eq!(poses.len(), 2);
        let p = &poses[0];
        assert_eq!((p.intervals, p.stats.samples), (2, 4000));
        assert!((p.mean_f_mps2().x() - 0.00075).abs() < 1e-12);
        // Pooled std ≥ each part's (the means differ).
        assert!(p.stats.f_std_mps2[0] >= 0.01 && p.stats.f_std_mps2[1] <= 0.0100001);
        assert!((p.duration_s - 40.0).abs() < 0.1, "{}", p.duration_s);
    }
}
