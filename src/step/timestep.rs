//! The time step (step 9): dt = C l0 / max|V|, bounded by dt_max and the viscous limit
//! 0.2 l0^2 / nu, shortened to land exactly on the next output time.

/// Courant-limited step for the largest speed `vmax`.
pub fn courant_step(courant: f64, l0: f64, vmax: f64, dt_max: f64, nu: f64) -> f64 {
    let mut dt = dt_max;
    if vmax > 0.0 {
        dt = dt.min(courant * l0 / vmax);
    }
    if nu > 0.0 {
        dt = dt.min(0.2 * l0 * l0 / nu);
    }
    dt
}

/// Shorten `dt` so that `t + dt` does not pass `next_output`; rather than a full step followed
/// by a sliver, the last two steps before an output are made equal.
pub fn land_on(t: f64, dt: f64, next_output: f64) -> f64 {
    let left = next_output - t;
    if left <= dt * (1.0 + 1e-9) {
        left.max(0.0)
    } else if left < 2.0 * dt {
        // two nearly equal steps instead of one full and one tiny
        0.5 * left
    } else {
        dt
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lands_exactly_on_output_times() {
        let mut t = 0.0;
        let mut outputs = vec![];
        let mut next = 0.1;
        for _ in 0..1000 {
            let dt = land_on(t, 0.013, next);
            t += dt;
            if (t - next).abs() < 1e-12 {
                outputs.push(t);
                next += 0.1;
            }
            if t >= 0.5 - 1e-12 {
                break;
            }
        }
        assert_eq!(outputs.len(), 5);
    }

    #[test]
    fn courant_limit() {
        assert!((courant_step(0.2, 0.01, 2.0, 1.0, 1e-6) - 0.001).abs() < 1e-15);
        assert_eq!(courant_step(0.2, 0.01, 0.0, 0.5, 0.0), 0.5);
    }
}
