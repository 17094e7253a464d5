//! Prescribed motion laws of a solid along x: fixed, the Goring solitary-wave piston
//! (method.md section 7), a ramped sinusoidal piston (regular waves) and a displacement time
//! series read from a CSV file (cubic Hermite interpolation, so velocity is continuous).

use crate::case::{Case, Motion};
use crate::waves::GoringPiston;
use std::f64::consts::PI;
use std::path::Path;

/// A displacement X(t) along x and its velocity U(t) = dX/dt.
#[derive(Debug, Clone, PartialEq)]
pub enum MotionLaw {
    Fixed,
    /// Displacement X(t) - X(t_start) of the Goring trajectory.
    Goring(GoringPiston),
    /// X = (S/2) r(t) sin(w (t - t0)), r a half-cosine ramp from 0 to 1 over `ramp` seconds.
    Sinusoidal {
        stroke: f64,
        period: f64,
        start: f64,
        ramp: f64,
    },
    Table(MotionTable),
}

impl MotionLaw {
    /// The law a case describes; reads a table's file. Errors are messages for the key.
    pub fn from_spec(spec: &Motion, case: &Case) -> Result<Self, String> {
        Ok(match spec {
            Motion::Fixed => MotionLaw::Fixed,
            Motion::Goring {
                height,
                depth,
                start,
                theory,
            } => {
                let d = case.depth_or(*depth);
                MotionLaw::Goring(GoringPiston::with_theory(
                    *height,
                    d,
                    case.fluid.gravity,
                    *start,
                    *theory,
                ))
            }
            Motion::Sinusoidal {
                stroke,
                period,
                start,
                ramp,
            } => MotionLaw::Sinusoidal {
                stroke: *stroke,
                period: *period,
                start: *start,
                ramp: if *ramp > 0.0 { *ramp } else { *period },
            },
            Motion::Table { file } => {
                let tab =
                    MotionTable::read(file).map_err(|e| format!("{}: {e}", file.display()))?;
                if tab.x[0].abs() > 1e-12 {
                    return Err(format!(
                        "{}: the first displacement must be 0 (the block's built position), found {}",
                        file.display(),
                        tab.x[0]
                    ));
                }
                MotionLaw::Table(tab)
            }
        })
    }

    pub fn is_fixed(&self) -> bool {
        matches!(self, MotionLaw::Fixed)
    }

    /// Displacement from the built position (m) and velocity (m/s) at time `t`.
    pub fn state(&self, t: f64) -> (f64, f64) {
        match self {
            MotionLaw::Fixed => (0.0, 0.0),
            MotionLaw::Goring(g) => (g.position(t) - g.position(g.start), g.velocity(t)),
            MotionLaw::Sinusoidal {
                stroke,
                period,
                start,
                ramp,
            } => {
                let tau = t - start;
                if tau <= 0.0 {
                    return (0.0, 0.0);
                }
                let w = 2.0 * PI / period;
                let (r, dr) = ramp_factor(tau, *ramp);
                let (sin, cos) = (w * tau).sin_cos();
                (
                    0.5 * stroke * r * sin,
                    0.5 * stroke * (dr * sin + r * w * cos),
                )
            }
            MotionLaw::Table(tab) => tab.eval(t),
        }
    }

    /// Displacement from the built position (m).
    pub fn displacement(&self, t: f64) -> f64 {
        self.state(t).0
    }

    /// Velocity (m/s).
    pub fn velocity(&self, t: f64) -> f64 {
        self.state(t).1
    }

    /// The least and largest displacement over `0..=end_time` (sampled at 2000 intervals;
    /// both 0 for a fixed body): how far the body may go behind and ahead of where it was built.
    pub fn displacement_range(&self, end_time: f64) -> (f64, f64) {
        if self.is_fixed() {
            return (0.0, 0.0);
        }
        const N: usize = 2000;
        (0..=N)
            .map(|k| self.displacement(end_time * k as f64 / N as f64))
            .fold((0.0, 0.0), |(lo, hi), x| (f64::min(lo, x), f64::max(hi, x)))
    }
}

/// Half-cosine ramp r(tau) and its derivative.
fn ramp_factor(tau: f64, ramp: f64) -> (f64, f64) {
    if ramp <= 0.0 || tau >= ramp {
        (1.0, 0.0)
    } else {
        let a = PI * tau / ramp;
        (0.5 * (1.0 - a.cos()), 0.5 * PI / ramp * a.sin())
    }
}

/// A displacement time series (time_s, x_m), interpolated by cubic Hermite splines with
/// central-difference slopes; held at the first value before it and the last value after it.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionTable {
    pub time: Vec<f64>,
    pub x: Vec<f64>,
    slope: Vec<f64>,
}

impl MotionTable {
    /// From samples; times must increase strictly. Returns a message on bad data.
    pub fn new(time: Vec<f64>, x: Vec<f64>) -> Result<Self, String> {
        if time.len() < 2 || time.len() != x.len() {
            return Err("expected at least two rows of time_s,x_m".into());
        }
        if let Some(k) = (1..time.len())
            .find(|&k| time[k].partial_cmp(&time[k - 1]) != Some(std::cmp::Ordering::Greater))
        {
            return Err(format!(
                "time must increase strictly: row {} has t = {} after t = {}",
                k + 1,
                time[k],
                time[k - 1]
            ));
        }
        if time.iter().chain(&x).any(|v| !v.is_finite()) {
            return Err("every value must be a finite number".into());
        }
        let n = time.len();
        let slope = (0..n)
            .map(|k| {
                let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
                let s = (x[b] - x[a]) / (time[b] - time[a]);
                // at rest at both ends: the motion starts and stops smoothly
                if k == 0 || k == n - 1 { 0.0 } else { s }
            })
            .collect();
        Ok(Self { time, x, slope })
    }

    /// Read a CSV with a header line and the columns `time_s,x_m`.
    pub fn read(path: &Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read: {e}"))?;
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let header = lines.next().map(|(_, l)| l).unwrap_or("");
        let cols: Vec<&str> = header.split(',').map(str::trim).collect();
        if cols.len() < 2 || cols[0] != "time_s" || cols[1] != "x_m" {
            return Err(format!(
                "expected the header `time_s,x_m`, found `{}`",
                header.trim()
            ));
        }
        let (mut time, mut x) = (vec![], vec![]);
        for (n, line) in lines {
            let f: Vec<&str> = line.split(',').map(str::trim).collect();
            let parse = |s: Option<&&str>| s.and_then(|s| s.parse::<f64>().ok());
            match (parse(f.first()), parse(f.get(1))) {
                (Some(t), Some(v)) => {
                    time.push(t);
                    x.push(v);
                }
                _ => return Err(format!("line {}: expected two numbers", n + 1)),
            }
        }
        Self::new(time, x)
    }

    /// (displacement, velocity) at `t`.
    pub fn eval(&self, t: f64) -> (f64, f64) {
        let n = self.time.len();
        if t <= self.time[0] {
            return (self.x[0], 0.0);
        }
        if t >= self.time[n - 1] {
            return (self.x[n - 1], 0.0);
        }
        let k = self.time.partition_point(|&s| s <= t) - 1;
        let h = self.time[k + 1] - self.time[k];
        let s = (t - self.time[k]) / h;
        let (p0, p1) = (self.x[k], self.x[k + 1]);
        let (m0, m1) = (self.slope[k] * h, self.slope[k + 1] * h);
        let (s2, s3) = (s * s, s * s * s);
        let x = (2.0 * s3 - 3.0 * s2 + 1.0) * p0
            + (s3 - 2.0 * s2 + s) * m0
            + (-2.0 * s3 + 3.0 * s2) * p1
            + (s3 - s2) * m1;
        let dx = (6.0 * s2 - 6.0 * s) * p0
            + (3.0 * s2 - 4.0 * s + 1.0) * m0
            + (-6.0 * s2 + 6.0 * s) * p1
            + (3.0 * s2 - 2.0 * s) * m1;
        (x, dx / h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn derivative(m: &MotionLaw, t: f64) -> f64 {
        let h = 1e-6;
        (m.displacement(t + h) - m.displacement(t - h)) / (2.0 * h)
    }

    #[test]
    fn sinusoid_starts_at_rest_and_velocity_matches() {
        let m = MotionLaw::Sinusoidal {
            stroke: 0.1,
            period: 1.2,
            start: 0.2,
            ramp: 1.2,
        };
        assert_eq!(m.displacement(0.1), 0.0);
        assert_eq!(m.velocity(0.2), 0.0);
        for t in [0.3, 0.9, 1.5, 2.7, 3.3] {
            assert!((derivative(&m, t) - m.velocity(t)).abs() < 1e-7);
        }
        // after the ramp the amplitude is S/2
        let peak = (0..1000)
            .map(|i| m.displacement(2.0 + i as f64 * 1.2e-3))
            .fold(0.0, f64::max);
        assert!((peak - 0.05).abs() < 1e-5);
    }

    #[test]
    fn table_interpolates_its_samples_with_continuous_velocity() {
        let t: Vec<f64> = (0..=20).map(|i| i as f64 * 0.1).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|&s| 0.05 * (1.0 - (PI * s / 2.0).cos()))
            .collect();
        let m = MotionLaw::Table(MotionTable::new(t.clone(), x.clone()).unwrap());
        for (ti, xi) in t.iter().zip(&x) {
            assert!((m.displacement(*ti) - xi).abs() < 1e-15);
        }
        for s in [0.15, 0.77, 1.33] {
            let exact = 0.05 * PI / 2.0 * (PI * s / 2.0).sin();
            assert!((m.velocity(s) - exact).abs() < 1e-3 * 0.08, "{s}");
            assert!((derivative(&m, s) - m.velocity(s)).abs() < 1e-6);
        }
        assert_eq!(m.displacement(5.0), x[20]);
    }

    #[test]
    fn table_rejects_time_that_does_not_increase() {
        let e = MotionTable::new(vec![0.0, 0.2, 0.1], vec![0.0; 3]).unwrap_err();
        assert!(e.contains("row 3"), "{e}");
        assert!(MotionTable::new(vec![0.0], vec![0.0]).is_err());
    }
}
