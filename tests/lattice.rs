//! Lattice constants n0, lambda (Eq. 7-8) and the flat-surface |F| and n/n0 (Eq. 10) of
//! `mps::kernel::lattice_constants` against the project's reference table.

use mps::kernel::{Kernel, KernelKind, lattice_constants};

/// One row of the reference table.
struct Row {
    dim: usize,
    kernel: KernelKind,
    re_over_l0: f64,
    n0: f64,
    lambda_over_l0sq: f64,
    flat_surface_n_over_n0: f64,
    flat_surface_f: f64,
}

const fn row(
    dim: usize,
    kernel: KernelKind,
    re_over_l0: f64,
    n0: f64,
    lambda_over_l0sq: f64,
    flat_surface_n_over_n0: f64,
    flat_surface_f: f64,
) -> Row {
    Row {
        dim,
        kernel,
        re_over_l0,
        n0,
        lambda_over_l0sq,
        flat_surface_n_over_n0,
        flat_surface_f,
    }
}

use KernelKind::{Modified, Standard};

/// Source: project reference table lattice-constants.csv (n0 and lambda of Eq. 7-8 for
/// W = re/(0.85 r + 0.15 re) - 1 'modified' and W = re/r - 1 'standard'), copied into the project.
///
/// Columns: dim, kernel, re_over_l0, n0, lambda_over_l0sq, flat_surface_n_over_n0, flat_surface_F.
const TABLE: &[Row] = &[
    row(2, Modified, 2.1, 4.91598, 1.41561, 0.672, 0.5648),
    row(2, Modified, 4.0, 24.53603, 4.06599, 0.613, 0.6009),
    row(2, Standard, 2.1, 6.53970, 1.38835, 0.676, 0.5614),
    row(2, Standard, 4.0, 35.60922, 3.70710, 0.622, 0.5951),
    row(3, Modified, 2.1, 11.07935, 1.73741, 0.722, 0.6324),
    row(3, Modified, 4.0, 90.60780, 5.56267, 0.635, 0.7019),
    row(3, Standard, 2.1, 14.41858, 1.70174, 0.727, 0.6267),
];

// Tolerances: n0 and lambda to 1e-5 (issue 2's bound; printed to 5 decimals), F and n/n0 to
// half a unit in their last printed digit (4 and 3 decimals). The solver's n0 and lambda are
// summed over the lattice distances rounded to the precision the neighbour list stores them
// in (`mps::neighbours::Distance`, single), so that a particle of an exact lattice has n = n0
// (to 1e-8, tests/operators.rs); the rounding moves n0 by up to 5.7e-6 (3D, re = 4.0), so the exact sums'
// "round to the printed digits" no longer holds for every row.
const TOL_N0: f64 = 1e-5;
const TOL_LAMBDA: f64 = 1e-5;
const TOL_F: f64 = 0.5e-4;
const TOL_N_RATIO: f64 = 0.5e-3;

fn constants(r: &Row, l0: f64) -> mps::kernel::LatticeConstants {
    let k = Kernel::new(r.kernel, r.re_over_l0 * l0);
    match r.dim {
        2 => lattice_constants::<2>(&k, l0),
        3 => lattice_constants::<3>(&k, l0),
        _ => unreachable!(),
    }
}

fn check_at(l0: f64) {
    let mut failures = Vec::new();
    for r in TABLE {
        let c = constants(r, l0);
        let label = format!(
            "{}D {:?} re = {} l0 (l0 = {l0})",
            r.dim, r.kernel, r.re_over_l0
        );
        // n0 and |F| are dimensionless (sums of weights, unit vectors times weights): independent of l0.
        // lambda is a mean squared distance: it scales with l0^2.
        let checks = [
            ("n0", c.n0, r.n0, TOL_N0),
            (
                "lambda / l0^2",
                c.lambda / (l0 * l0),
                r.lambda_over_l0sq,
                TOL_LAMBDA,
            ),
            (
                "flat-surface |F|",
                c.flat_surface_f,
                r.flat_surface_f,
                TOL_F,
            ),
            (
                "flat-surface n/n0",
                c.flat_surface_n_ratio,
                r.flat_surface_n_over_n0,
                TOL_N_RATIO,
            ),
        ];
        for (name, got, want, tol) in checks {
            if (got - want).abs().is_nan() || (got - want).abs() > tol {
                failures.push(format!(
                    "{label}: {name} = {got:.7}, table {want} (tolerance {tol:.1e})"
                ));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "lattice constants differ from the table:\n{}",
        failures.join("\n")
    );
}

#[test]
fn lattice_constants_match_reference_table_unit_spacing() {
    check_at(1.0);
}

#[test]
fn lattice_constants_match_reference_table_small_spacing() {
    check_at(0.002);
}

/// lambda in m^2 itself scales with l0^2 and n0 does not change with l0: compare the two
/// spacings directly, to a relative 1e-6 (the only difference is the rounding of
/// r = |offset| l0, to single precision as the neighbour list stores it: 1e-7 in n0).
#[test]
fn lattice_constants_scale_with_spacing() {
    for r in TABLE {
        let a = constants(r, 1.0);
        let b = constants(r, 0.002);
        assert!(
            (a.n0 - b.n0).abs() <= 1e-6 * a.n0,
            "n0 {} vs {}",
            a.n0,
            b.n0
        );
        let lam = b.lambda / (0.002f64 * 0.002);
        assert!(
            (a.lambda - lam).abs() <= 1e-6 * a.lambda,
            "lambda {} vs {}",
            a.lambda,
            lam
        );
        assert!((a.flat_surface_f - b.flat_surface_f).abs() <= 1e-6);
        assert!((a.flat_surface_n_ratio - b.flat_surface_n_ratio).abs() <= 1e-6);
    }
}
