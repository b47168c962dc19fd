//! Smooth time profiles of one scalar channel (speed, course, height, an attitude angle) inside
//! one segment, with their first and second time derivatives in closed form.
//!
//! Every profile is built from the quintic "smootherstep" `S(u) = 6u⁵ − 15u⁴ + 10u³`, whose
//! first and second derivatives vanish at both ends. A channel therefore starts and ends each
//! segment with zero rate change and zero rate curvature, so speed, course, height and attitude
//! are C² across segment boundaries (accelerations and attitude rates continuous), as a real
//! vehicle's are. The joins where the third derivative jumps are reported by
//! [`Profile::joins_s`] so that numerical checks can stay away from them.

use core::f64::consts::TAU;

/// A value with its first and second time derivatives `(x, ẋ, ẍ)` in the channel's unit
/// (per s, per s²).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Jet {
    /// Value.
    pub v: f64,
    /// First derivative (unit/s).
    pub d1: f64,
    /// Second derivative (unit/s²).
    pub d2: f64,
}

impl Jet {
    /// A constant.
    pub const fn constant(v: f64) -> Self {
        Self {
            v,
            d1: 0.0,
            d2: 0.0,
        }
    }

    /// The jet scaled by `k`.
    pub fn scale(self, k: f64) -> Self {
        Self {
            v: self.v * k,
            d1: self.d1 * k,
            d2: self.d2 * k,
        }
    }
}

/// Sum of two jets.
impl core::ops::Add for Jet {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self {
            v: self.v + o.v,
            d1: self.d1 + o.d1,
            d2: self.d2 + o.d2,
        }
    }
}

/// Product of two jets (Leibniz rule).
impl core::ops::Mul for Jet {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Self {
            v: self.v * o.v,
            d1: self.d1 * o.v + self.v * o.d1,
            d2: self.d2 * o.v + 2.0 * self.d1 * o.d1 + self.v * o.d2,
        }
    }
}

/// `S(u)`, `S'(u)`, `S''(u)` of the smootherstep on `u ∈ [0, 1]` (clamped outside).
fn smootherstep(u: f64) -> (f64, f64, f64) {
    if u <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    if u >= 1.0 {
        return (1.0, 0.0, 0.0);
    }
    let s = u * u * u * (u * (6.0 * u - 15.0) + 10.0);
    let d1 = 30.0 * u * u * (u - 1.0) * (u - 1.0);
    let d2 = 60.0 * u * (u - 1.0) * (2.0 * u - 1.0);
    (s, d1, d2)
}

/// `∫₀ᵘ S(x) dx = u⁶ − 3u⁵ + 5u⁴/2` on `u ∈ [0, 1]`; `1/2` at `u = 1`.
fn smootherstep_integral(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    u * u * u * u * (u * (u - 3.0) + 2.5)
}

/// A smooth trapezoid window on `[0, T]`: rises from 0 to 1 over `ramp` s with the
/// smootherstep, stays at 1, falls back to 0 over the last `ramp` s (`2 ramp ≤ T`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// Length T of the window (s).
    pub duration_s: f64,
    /// Rise and fall time (s), `0 < ramp ≤ T/2`.
    pub ramp_s: f64,
}

impl Window {
    /// `W(τ)` with its derivatives (1/s, 1/s²) at `tau_s` s into the window.
    pub fn jet(&self, tau_s: f64) -> Jet {
        let (t, a) = (self.duration_s, self.ramp_s);
        if tau_s < a {
            let (s, d1, d2) = smootherstep(tau_s / a);
            Jet {
                v: s,
                d1: d1 / a,
                d2: d2 / (a * a),
            }
        } else if tau_s > t - a {
            let (s, d1, d2) = smootherstep((t - tau_s) / a);
            Jet {
                v: s,
                d1: -d1 / a,
                d2: d2 / (a * a),
            }
        } else {
            Jet::constant(1.0)
        }
    }

    /// `∫₀^τ W` (s); `T − ramp` over the whole window.
    pub fn integral(&self, tau_s: f64) -> f64 {
        let (t, a) = (self.duration_s, self.ramp_s);
        let tau = tau_s.clamp(0.0, t);
        if tau < a {
            a * smootherstep_integral(tau / a)
        } else if tau > t - a {
            (t - a) - a * smootherstep_integral((t - tau) / a)
        } else {
            0.5 * a + (tau - a)
        }
    }

    /// The area under the whole window, `T − ramp` (s).
    pub fn area_s(&self) -> f64 {
        self.duration_s - self.ramp_s
    }

    /// Local times (s) where the window's third derivative jumps.
    fn joins_s(&self) -> [f64; 2] {
        [self.ramp_s, self.duration_s - self.ramp_s]
    }
}

/// The shape of one channel over one segment, in local time `τ ∈ [0, T]` (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Profile {
    /// `x = x0`.
    Constant(f64),
    /// `ẋ = rate · W(τ)`: a rate that ramps in, holds, ramps out (turn, climb, speed change).
    /// The total change is `rate · (T − ramp)`.
    Ramp {
        /// Value at τ = 0.
        x0: f64,
        /// Plateau rate (unit/s).
        rate: f64,
        /// The rate's window.
        window: Window,
    },
    /// `x = x0 + Δ S(τ/ramp)`: a move to a new value over the first `ramp` s, then hold (static
    /// slews between poses).
    Step {
        /// Value at τ = 0.
        x0: f64,
        /// Total change.
        delta: f64,
        /// Duration of the move (s), > 0.
        ramp_s: f64,
    },
}

impl Profile {
    /// A ramp that changes the value by `delta` over `window`.
    pub fn ramp_by(x0: f64, delta: f64, window: Window) -> Self {
        Self::Ramp {
            x0,
            rate: delta / window.area_s(),
            window,
        }
    }

    /// A step by `delta` over `ramp_s` s, or a constant when there is nothing to move.
    pub fn step_by(x0: f64, delta: f64, ramp_s: f64) -> Self {
        if delta == 0.0 {
            Self::Constant(x0)
        } else {
            Self::Step { x0, delta, ramp_s }
        }
    }

    /// `(x, ẋ, ẍ)` at local time `tau_s`.
    pub fn jet(&self, tau_s: f64) -> Jet {
        match *self {
            Self::Constant(x0) => Jet::constant(x0),
            Self::Ramp { x0, rate, window } => {
                let w = window.jet(tau_s);
                Jet {
                    v: x0 + rate * window.integral(tau_s),
                    d1: rate * w.v,
                    d2: rate * w.d1,
                }
            }
            Self::Step { x0, delta, ramp_s } => {
                let (s, d1, d2) = smootherstep(tau_s / ramp_s);
                Jet {
                    v: x0 + delta * s,
                    d1: delta * d1 / ramp_s,
                    d2: delta * d2 / (ramp_s * ramp_s),
                }
            }
        }
    }

    /// The value at the end of the segment (local time `duration_s`).
    pub fn end_value(&self, duration_s: f64) -> f64 {
        match *self {
            Self::Constant(x0) => x0,
            Self::Ramp { x0, rate, window } => x0 + rate * window.integral(duration_s),
            Self::Step { x0, delta, .. } => x0 + delta,
        }
    }

    /// Local times (s) inside the segment where the third derivative jumps.
    pub fn joins_s(&self) -> Vec<f64> {
        match *self {
            Self::Constant(_) => Vec::new(),
            Self::Ramp { window, .. } => window.joins_s().to_vec(),
            Self::Step { ramp_s, .. } => vec![ramp_s],
        }
    }
}

/// A sinusoidal swing `x = A W(τ) sin(2π τ / P)`, faded in and out by a [`Window`]
/// (roll/pitch swings, heave).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Swing {
    /// Amplitude A (channel unit).
    pub amplitude: f64,
    /// Period P (s), > 0.
    pub period_s: f64,
    /// Fade-in/out window.
    pub window: Window,
}

impl Swing {
    /// `(x, ẋ, ẍ)` at local time `tau_s`.
    pub fn jet(&self, tau_s: f64) -> Jet {
        if self.amplitude == 0.0 {
            return Jet::default();
        }
        let w = TAU / self.period_s;
        let (s, c) = (w * tau_s).sin_cos();
        let wave = Jet {
            v: s,
            d1: w * c,
            d2: -w * w * s,
        };
        (self.window.jet(tau_s) * wave).scale(self.amplitude)
    }

    /// Local times (s) where the third derivative jumps.
    pub fn joins_s(&self) -> Vec<f64> {
        if self.amplitude == 0.0 {
            Vec::new()
        } else {
            self.window.joins_s().to_vec()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn numeric(f: impl Fn(f64) -> f64, t: f64) -> (f64, f64) {
        let h = 1e-4;
        let d1 = (f(t + h) - f(t - h)) / (2.0 * h);
        let d2 = (f(t + h) - 2.0 * f(t) + f(t - h)) / (h * h);
        (d1, d2)
    }

    #[test]
    fn ramp_derivatives_match_finite_differences() {
        let window = Window {
            duration_s: 20.0,
            ramp_s: 4.0,
        };
        let p = Profile::ramp_by(1.0, 3.0, window);
        for &t in &[0.5, 2.0, 3.9, 7.0, 17.0, 19.5] {
            let j = p.jet(t);
            let (d1, d2) = numeric(|t| p.jet(t).v, t);
            assert!((j.d1 - d1).abs() < 1e-7, "{t}: {} vs {d1}", j.d1);
            assert!((j.d2 - d2).abs() < 1e-4, "{t}: {} vs {d2}", j.d2);
        }
        assert!((p.end_value(20.0) - 4.0).abs() < 1e-12);
        assert!((window.integral(20.0) - 16.0).abs() < 1e-12);
    }

    #[test]
    fn swing_and_step_derivatives() {
        let s = Swing {
            amplitude: 0.2,
            period_s: 7.0,
            window: Window {
                duration_s: 30.0,
                ramp_s: 5.0,
            },
        };
        let st = Profile::step_by(0.0, 1.5, 6.0);
        for &t in &[1.0, 4.0, 12.0, 27.0] {
            let (d1, d2) = numeric(|t| s.jet(t).v, t);
            assert!((s.jet(t).d1 - d1).abs() < 1e-7 && (s.jet(t).d2 - d2).abs() < 1e-4);
            let (d1, d2) = numeric(|t| st.jet(t).v, t);
            assert!((st.jet(t).d1 - d1).abs() < 1e-7 && (st.jet(t).d2 - d2).abs() < 1e-4);
        }
        assert_eq!(s.jet(0.0), Jet::default());
    }
}
