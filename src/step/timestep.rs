//! The time step (step 9): dt = C l0 / max|V|, bounded by dt_max and the viscous limit
//! 0.2 l0^2 / nu, the steps to the next output time made equal so as to land on it exactly.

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

/// The step towards `next_output`: the time left divided into the fewest equal steps no longer
/// than `dt`, so the output is reached exactly and every step on the way is shortened alike (by
/// at most one step's share of the interval). Shortening only the last one or two steps, as
/// before stop 34, cut them to 0.5-1.0 of the Courant step at every output time, and the
/// pressure of such a step jumps: the number-density source grows as 1/dt^2 and the wall's
/// impulse term as 1/dt (at l0 = 2 mm a plate's force read 50-136 N/m at output times between
/// samples of 2-30 N/m).
pub fn land_on(t: f64, dt: f64, next_output: f64) -> f64 {
    let left = next_output - t;
    if left <= dt * (1.0 + 1e-9) {
        return left.max(0.0);
    }
    left / (left / dt).ceil()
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
    fn the_steps_to_an_output_are_equal() {
        // a Courant step of 0.013 s and outputs every 0.1 s: eight steps of 0.0125 s each
        let (mut t, mut next, mut steps) = (0.0, 0.1, vec![]);
        while t < 0.3 - 1e-12 {
            let dt = land_on(t, 0.013, next);
            steps.push(dt);
            t += dt;
            if (t - next).abs() < 1e-12 {
                t = next;
                next += 0.1;
            }
        }
        assert_eq!(steps.len(), 24);
        for dt in &steps {
            assert!((dt - 0.0125).abs() < 1e-12, "{dt}");
        }
        // a Courant step falling by 0.1 % a step: no step is cut below 0.9 of it (the old
        // landing cut the last two to 0.5-1.0), and none exceeds it
        let (mut t, mut c) = (0.0, 0.0013);
        while t < 0.1 - 1e-12 {
            let dt = land_on(t, c, 0.1);
            assert!(
                dt <= c * (1.0 + 1e-12) && dt >= 0.9 * c,
                "step {dt} against {c}"
            );
            t += dt;
            c *= 0.999;
        }
        assert!((t - 0.1).abs() < 1e-12);
    }

    #[test]
    fn courant_limit() {
        assert!((courant_step(0.2, 0.01, 2.0, 1.0, 1e-6) - 0.001).abs() < 1e-15);
        assert_eq!(courant_step(0.2, 0.01, 0.0, 0.5, 0.0), 0.5);
    }
}
