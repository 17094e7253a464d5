//! Consistency of the particle interaction models on the square (2D) and cubic (3D) lattice:
//! gradient of a linear field, Laplacian of |r|^2 and divergence of a linear vector field.
//!
//! On a full lattice support every odd moment sum_j W r_ij^(odd) vanishes by symmetry and
//! sum_j W r_ij r_ij^T / r^2 = (n0 / D) I (cubic symmetry, trace n0), so the MPS operators
//! of Eq. 4-6 are exact for these fields at fully surrounded particles. The tolerance asked
//! for is 1% relative; in practice the error is float rounding (~1e-12), so 1% only guards
//! against a wrong constant (n0, lambda, the factor D) or a wrong sign, each of which would
//! give an error of order one.

use mps::dim::Vector;
use mps::kernel::KernelKind;
use mps::method::{GradientKind, GradientReference};
use mps::neighbours::NeighbourList;
use mps::operators::Operators;
use mps::particles::{Kind, Particles};
use mps::step::correct::pressure_gradient;

/// Relative tolerance of the brief: 1%.
const REL_TOL: f64 = 0.01;

const L0: f64 = 0.01;

/// Lattice offset from the origin, so that positions are not symmetric about 0 (a field that
/// is wrongly evaluated relative to the origin would show).
const ORIGIN: f64 = 0.123;

struct Lattice<const D: usize> {
    p: Particles<D>,
    /// Lattice index of each particle.
    idx: Vec<[usize; D]>,
    side: usize,
}

fn lattice<const D: usize>(side: usize, jitter: f64) -> Lattice<D> {
    let mut p = Particles::<D>::default();
    let mut idx = Vec::new();
    let total = side.pow(D as u32);
    let mut seed: u64 = 0x9E37_79B9_7F4A_7C15;
    for code in 0..total {
        let mut c = code;
        let mut id = [0usize; D];
        let mut x = [0.0; D];
        for k in 0..D {
            id[k] = c % side;
            c /= side;
            // deterministic pseudo-random jitter in [-jitter, jitter] l0 (xorshift)
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
            x[k] = ORIGIN + (id[k] as f64 + jitter * (2.0 * u - 1.0)) * L0;
        }
        p.push(x, Kind::Fluid, -1, [0.0; D]);
        idx.push(id);
    }
    assert!(
        p.carrier.iter().all(|&c| c),
        "push() must make fluid particles pressure carriers"
    );
    Lattice { p, idx, side }
}

struct Setup<const D: usize> {
    ops: Operators<D>,
    nb: NeighbourList,
}

fn setup<const D: usize>(lat: &Lattice<D>, re_small: f64, re_lap: f64) -> Setup<D> {
    let ops = Operators::<D>::new(KernelKind::Modified, L0, re_small, re_lap);
    let mut nb = NeighbourList::new(ops.search_radius());
    nb.rebuild(&lat.p.pos);
    Setup { ops, nb }
}

/// Particles farther than the search radius (in whole cells, rounded up) from the border.
fn interior<const D: usize>(lat: &Lattice<D>, radius_over_l0: f64) -> Vec<usize> {
    let m = radius_over_l0.ceil() as usize + 1;
    let out: Vec<usize> = (0..lat.p.len())
        .filter(|&i| lat.idx[i].iter().all(|&c| c >= m && c + m < lat.side))
        .collect();
    assert!(!out.is_empty(), "lattice too small for an interior");
    out
}

fn rel_err<const D: usize>(got: &Vector<D>, want: &Vector<D>) -> f64 {
    let scale = want.iter().map(|v| v * v).sum::<f64>().sqrt();
    let diff = (0..D)
        .map(|k| (got[k] - want[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    diff / scale
}

fn check_gradient<const D: usize>(
    side: usize,
    re_lap: f64,
    jitter: f64,
    kinds: &[(GradientKind, GradientReference)],
) {
    let mut lat = lattice::<D>(side, jitter);
    let s = setup(&lat, 2.1, re_lap);
    // phi = a.r + c, gradient a
    let a: Vector<D> = std::array::from_fn(|k| [3.0e3, -1.7e3, 0.9e3][k]);
    let c = 2.5e2;
    for i in 0..lat.p.len() {
        lat.p.pressure[i] = mps::dim::dot(&a, &lat.p.pos[i]) + c;
    }
    for &(kind, reference) in kinds {
        let mut worst: f64 = 0.0;
        for &i in &interior(&lat, s.ops.search_radius() / L0) {
            let g = pressure_gradient(&s.ops, &s.nb, &lat.p, kind, reference, i);
            let e = rel_err(&g, &a);
            assert!(
                e < REL_TOL,
                "{D}D {kind:?}/{reference:?} jitter {jitter}: particle {i} gradient {g:?}, exact {a:?}, rel. error {e:.3e}"
            );
            worst = worst.max(e);
        }
        eprintln!("{D}D {kind:?}/{reference:?} jitter {jitter}: worst rel. error {worst:.2e}");
    }
}

const LATTICE_KINDS: &[(GradientKind, GradientReference)] = &[
    (GradientKind::Corrected, GradientReference::Own),
    (GradientKind::Corrected, GradientReference::Minimum),
    // Koshizuka always subtracts the minimum; the reference setting does not matter
    (GradientKind::Koshizuka, GradientReference::Own),
    (GradientKind::Koshizuka, GradientReference::Minimum),
];

#[test]
fn gradient_of_linear_field_2d_re_lap_4() {
    check_gradient::<2>(30, 4.0, 0.0, LATTICE_KINDS);
}

#[test]
fn gradient_of_linear_field_2d_re_lap_2_1() {
    check_gradient::<2>(30, 2.1, 0.0, LATTICE_KINDS);
}

#[test]
fn gradient_of_linear_field_3d() {
    check_gradient::<3>(14, 2.1, 0.0, LATTICE_KINDS);
}

/// The corrected gradient is exact for linear fields on any (non-degenerate) support, not only
/// on the lattice: check it on a lattice jittered by up to 0.2 l0. (The other forms are not
/// expected to be exact there, so they are not tested.)
#[test]
fn corrected_gradient_is_exact_on_a_disordered_support() {
    let kinds = &[(GradientKind::Corrected, GradientReference::Own)];
    check_gradient::<2>(30, 4.0, 0.2, kinds);
    check_gradient::<3>(14, 2.1, 0.2, kinds);
}

fn check_laplacian<const D: usize>(side: usize, re_lap: f64) {
    let lat = lattice::<D>(side, 0.0);
    let s = setup(&lat, 2.1, re_lap);
    // phi = |r|^2, Laplacian 2D
    let f: Vec<f64> = lat.p.pos.iter().map(mps::dim::norm2).collect();
    let exact = 2.0 * D as f64;
    let mut worst: f64 = 0.0;
    for &i in &interior(&lat, s.ops.search_radius() / L0) {
        let lap = s.ops.laplacian_scalar(&s.nb, &f, i);
        let e = (lap - exact).abs() / exact;
        assert!(
            e < REL_TOL,
            "{D}D re_lap {re_lap}: particle {i} Laplacian {lap}, exact {exact}, rel. error {e:.3e}"
        );
        worst = worst.max(e);
    }
    eprintln!("{D}D re_lap {re_lap}: Laplacian worst rel. error {worst:.2e}");
}

#[test]
fn laplacian_of_quadratic_field_2d_re_lap_4() {
    check_laplacian::<2>(30, 4.0);
}

#[test]
fn laplacian_of_quadratic_field_2d_re_lap_2_1() {
    check_laplacian::<2>(30, 2.1);
}

#[test]
fn laplacian_of_quadratic_field_3d() {
    check_laplacian::<3>(14, 2.1);
}

/// The vector Laplacian applies the scalar one per component: on V = (|r|^2, 3|r|^2, ...) it
/// gives 2D (1, 3, ...).
#[test]
fn vector_laplacian_of_quadratic_field_2d() {
    let lat = lattice::<2>(30, 0.0);
    let s = setup(&lat, 2.1, 4.0);
    let v: Vec<[f64; 2]> = lat
        .p
        .pos
        .iter()
        .map(|x| {
            let r2 = mps::dim::norm2(x);
            [r2, 3.0 * r2]
        })
        .collect();
    let exact = [4.0, 12.0];
    for &i in &interior(&lat, s.ops.search_radius() / L0) {
        let lap = s.ops.laplacian_vector(&s.nb, &v, i);
        let e = rel_err(&lap, &exact);
        assert!(
            e < REL_TOL,
            "particle {i}: vector Laplacian {lap:?}, exact {exact:?}"
        );
    }
}

fn check_divergence<const D: usize>(side: usize, re_lap: f64) {
    let lat = lattice::<D>(side, 0.0);
    let s = setup(&lat, 2.1, re_lap);
    // V = A r + b, divergence trace A
    let a_full = [[1.3, -0.4, 0.7], [2.1, -0.6, 0.2], [0.5, 0.8, 1.9]];
    let b = [0.3, -0.2, 0.1];
    let v: Vec<Vector<D>> = lat
        .p
        .pos
        .iter()
        .map(|x| std::array::from_fn(|r| (0..D).map(|c| a_full[r][c] * x[c]).sum::<f64>() + b[r]))
        .collect();
    let exact: f64 = (0..D).map(|k| a_full[k][k]).sum();
    assert!(exact.abs() > 0.1);
    let mut worst: f64 = 0.0;
    for &i in &interior(&lat, s.ops.search_radius() / L0) {
        let div = s.ops.divergence(&s.nb, &lat.p.pos, &v, i);
        let e = (div - exact).abs() / exact.abs();
        assert!(
            e < REL_TOL,
            "{D}D: particle {i} divergence {div}, exact {exact}, rel. error {e:.3e}"
        );
        worst = worst.max(e);
    }
    eprintln!("{D}D: divergence worst rel. error {worst:.2e}");
}

#[test]
fn divergence_of_linear_field_2d_re_lap_4() {
    check_divergence::<2>(30, 4.0);
}

#[test]
fn divergence_of_linear_field_2d_re_lap_2_1() {
    check_divergence::<2>(30, 2.1);
}

#[test]
fn divergence_of_linear_field_3d() {
    check_divergence::<3>(14, 2.1);
}

/// Number density of an interior particle equals the lattice n0 the operators use: the
/// operators' constants and the neighbour list agree. Both sum the weights of the lattice
/// distances rounded to the stored precision (single); a particle's distances come from
/// positions in double precision, whose differences are not exact multiples of l0, so an
/// occasional distance rounds to the neighbouring single value: 1.5e-9 relative in the
/// Laplacian's density here (were the constants summed in double precision: up to 5e-7,
/// 3D, re = 2.1 l0).
#[test]
fn interior_number_density_equals_n0() {
    let lat = lattice::<2>(30, 0.0);
    let s = setup(&lat, 2.1, 4.0);
    for &i in &interior(&lat, s.ops.search_radius() / L0) {
        let n = s.ops.number_density(&s.nb, i);
        assert!(
            (n - s.ops.n0()).abs() <= 1e-8 * s.ops.n0(),
            "particle {i}: n = {n}, n0 = {}",
            s.ops.n0()
        );
        // the Laplacian's own density: the sum of its weights is lap_c.n0
        let nl: f64 = s.nb.range(i).map(|q| s.ops.lap.w(s.nb.dist(q))).sum();
        assert!(
            (nl - s.ops.lap_c.n0).abs() <= 1e-8 * nl,
            "{nl} against {}",
            s.ops.lap_c.n0
        );
    }
}

/// A linear velocity field V = A r + b on a disordered lattice (jitter 0.2 l0).
fn linear_velocity<const D: usize>(side: usize) -> (Lattice<D>, [[f64; D]; D]) {
    let mut lat = lattice::<D>(side, 0.2);
    let a: [[f64; D]; D] =
        std::array::from_fn(|r| std::array::from_fn(|c| 0.7 * r as f64 - 1.3 * c as f64 + 0.4));
    for i in 0..lat.p.len() {
        let x = lat.p.pos[i];
        lat.p.vel[i] = std::array::from_fn(|r| (0..D).map(|c| a[r][c] * x[c]).sum::<f64>() + 0.25);
    }
    (lat, a)
}

/// The corrected velocity gradient is exact for a linear field at every particle, the block's
/// border included (one-sided supports: the free surface, the walls).
fn check_velocity_gradient<const D: usize>(side: usize) {
    let (lat, a) = linear_velocity::<D>(side);
    let s = setup(&lat, 2.1, 2.1);
    let mut g = vec![];
    s.ops
        .velocity_gradients(&s.nb, &lat.p.kind, &lat.p.pos, &lat.p.vel, &mut g);
    let scale = a.iter().flatten().map(|v| v.abs()).fold(0.0, f64::max);
    for (i, gi) in g.iter().enumerate() {
        for r in 0..D {
            for c in 0..D {
                assert!(
                    (gi[r][c] - a[r][c]).abs() < 1e-9 * scale,
                    "{D}D particle {i}: dV{r}/dx{c} = {} (exact {})",
                    gi[r][c],
                    a[r][c]
                );
            }
        }
    }
}

#[test]
fn velocity_gradient_is_exact_for_linear_fields_to_the_border() {
    check_velocity_gradient::<2>(20);
    check_velocity_gradient::<3>(9);
}

/// The `linear-exact` velocity filter leaves a linear field unchanged everywhere (to rounding);
/// the `plain` one changes it at the border (where the support is one-sided). Both conserve
/// the momentum of the particles.
fn check_filter<const D: usize>(side: usize) {
    use mps::method::FilterForm;
    use mps::step::smoothing::smooth;
    for form in [FilterForm::Plain, FilterForm::LinearExact] {
        let (mut lat, _) = linear_velocity::<D>(side);
        let s = setup(&lat, 2.1, 2.1);
        let before = lat.p.vel.clone();
        let momentum = |v: &[Vector<D>]| -> Vector<D> {
            std::array::from_fn(|k| v.iter().map(|x| x[k]).sum::<f64>())
        };
        let m0 = momentum(&before);
        let (mut grad, mut buf) = (vec![], vec![]);
        smooth(&s.ops, &s.nb, &mut lat.p, 0.05, form, &mut grad, &mut buf);
        let change = before
            .iter()
            .zip(&lat.p.vel)
            .map(|(a, b)| rel_err(b, a))
            .fold(0.0, f64::max);
        let m1 = momentum(&lat.p.vel);
        assert!(
            rel_err(&m1, &m0) < 1e-12,
            "{D}D {form:?}: momentum {m0:?} -> {m1:?}"
        );
        match form {
            FilterForm::LinearExact => assert!(
                change < 1e-12,
                "{D}D linear-exact changed a linear field by {change:.2e}"
            ),
            FilterForm::Plain => assert!(
                change > 1e-4,
                "{D}D plain filter left the border unchanged ({change:.2e}): the test would not see the difference"
            ),
        }
    }
}

#[test]
fn linear_exact_velocity_filter_keeps_linear_fields() {
    check_filter::<2>(20);
    check_filter::<3>(9);
}

/// With `velocity_correction`, shifting carries a linear velocity field with the particles:
/// after the shift every particle has the field's value at its new position (to the rounding
/// of the exact gradient); without it, it keeps its old value.
#[test]
fn shifting_with_velocity_correction_carries_a_linear_field() {
    use mps::method::ShiftingParams;
    use mps::step::shifting::shift;
    fn check<const D: usize>(side: usize) {
        for correct in [false, true] {
            let (mut lat, a) = linear_velocity::<D>(side);
            let s = setup(&lat, 2.1, 2.1);
            let params = ShiftingParams {
                coefficient: 0.1,
                velocity_correction: correct,
                ..ShiftingParams::default()
            };
            let before = lat.p.pos.clone();
            let (mut grad, mut buf) = (vec![], vec![]);
            shift(
                &s.ops, &s.nb, &mut lat.p, &params, 1e-3, &mut grad, &mut buf,
            );
            let (mut moved, mut worst) = (0.0f64, 0.0f64);
            for ((x, v), x_old) in lat.p.pos.iter().zip(&lat.p.vel).zip(&before) {
                moved = moved.max(rel_err(x, x_old));
                let exact: Vector<D> =
                    std::array::from_fn(|r| (0..D).map(|c| a[r][c] * x[c]).sum::<f64>() + 0.25);
                worst = worst.max(rel_err(v, &exact));
            }
            assert!(moved > 1e-4, "{D}D: the particles moved ({moved:.2e})");
            if correct {
                assert!(
                    worst < 1e-10,
                    "{D}D corrected: velocity off the field by {worst:.2e}"
                );
            } else {
                assert!(
                    worst > 1e-5,
                    "{D}D uncorrected: off the field by {worst:.2e}"
                );
            }
        }
    }
    check::<2>(20);
    check::<3>(9);
}

/// The shift near a free surface (`method.shifting.tangential_band`), on a still lattice block
/// whose top row is marked as the surface: the surface particles are never shifted across the
/// surface; with the default band the row under them is not shifted either, with `surface`
/// it is pushed up towards the surface row (its support lacks the layer above the surface).
#[test]
fn shifting_next_to_the_surface_follows_the_tangential_band() {
    use mps::method::{ShiftingParams, TangentialBand};
    use mps::step::shifting::shift;
    let side = 13;
    let column = side / 2;
    for band in [
        TangentialBand::SurfaceAndNeighbours,
        TangentialBand::Surface,
    ] {
        let mut lat = lattice::<2>(side, 0.0);
        for i in 0..lat.p.len() {
            lat.p.surface[i] = lat.idx[i][1] == side - 1;
        }
        let s = setup(&lat, 2.1, 2.1);
        let params = ShiftingParams {
            coefficient: 0.1,
            tangential_band: band,
            ..ShiftingParams::default()
        };
        let before = lat.p.pos.clone();
        let (mut grad, mut buf) = (vec![], vec![]);
        shift(
            &s.ops, &s.nb, &mut lat.p, &params, 1e-3, &mut grad, &mut buf,
        );
        let moved = |row: usize| {
            let i = (0..lat.p.len())
                .find(|&i| lat.idx[i] == [column, row])
                .unwrap();
            [
                (lat.p.pos[i][0] - before[i][0]) / L0,
                (lat.p.pos[i][1] - before[i][1]) / L0,
            ]
        };
        let top = moved(side - 1);
        assert!(
            top[0].abs() < 1e-12 && top[1].abs() < 1e-12,
            "{band:?}: a surface particle is not shifted across the surface: {top:?}"
        );
        let under = moved(side - 2);
        eprintln!("{band:?}: the row under the surface moved {under:?} l0");
        assert!(
            under[0].abs() < 1e-12,
            "{band:?}: no sideways shift mid-block: {under:?}"
        );
        match band {
            TangentialBand::SurfaceAndNeighbours => assert!(
                under[1].abs() < 1e-12,
                "the row under the surface is not shifted: {under:?}"
            ),
            TangentialBand::Surface => assert!(
                under[1] > 1e-4,
                "the row under the surface closes up on it: {under:?}"
            ),
        }
    }
}
