//! The pressure Poisson matrix of a running still-water case is symmetric, and the
//! Jacobi-preconditioned conjugate gradient agrees with the sparse Cholesky solve on it; so do
//! the multigrid-preconditioned ones, and our smoothed-aggregation V-cycle is symmetric on it.

use mps::case::{Case, preset};
use mps::linsolve::{
    CgWork, CsrMatrix, Jacobi, RowProducts, SaCycle, SaSettings, SlicedMatrix, SmoothedAggregation,
    Solver, SparseRows, cholesky_solve, conjugate_gradient,
};
use mps::method::{Scheme, SolverKind, SolverParams};
use mps::pipeline::Simulation;

/// Still water at l0 = 0.01 (2D: 50 x 11 fluid particles plus the tank), with the method
/// of `scheme`.
fn still_water(scheme: Scheme) -> Case {
    let mut case = preset("still-water").expect("the still-water preset exists");
    case.l0 = 0.01;
    case.scheme = scheme;
    case.method = scheme.params();
    mps::case::validate(&case, "test still-water").expect("a valid case");
    case
}

/// Simulation after a few steps, so that the matrix and source come from a moved state.
fn advanced(scheme: Scheme, steps: usize) -> Simulation<2> {
    let case = still_water(scheme);
    let mut sim = Simulation::<2>::new(&case);
    for _ in 0..steps {
        let dt = sim.courant_dt();
        sim.advance(dt).expect("still water advances");
    }
    sim
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// The assembled matrix (sliced) in CSR.
fn csr(m: &SlicedMatrix) -> CsrMatrix {
    let mut a = CsrMatrix::default();
    m.to_csr(&mut a);
    a
}

fn residual(a: &CsrMatrix, b: &[f64], x: &[f64]) -> f64 {
    let mut ax = vec![0.0; a.n];
    a.mul(x, &mut ax);
    let r: f64 = b
        .iter()
        .zip(&ax)
        .map(|(b, q)| (b - q).powi(2))
        .sum::<f64>()
        .sqrt();
    r / b.iter().map(|v| v * v).sum::<f64>().sqrt()
}

fn check(scheme: Scheme) {
    let sim = advanced(scheme, 5);
    let a = &csr(&sim.pressure.matrix);
    let b = &sim.pressure.rhs;
    assert!(
        a.n > 300,
        "{scheme:?}: expected several hundred unknowns, found {}",
        a.n
    );
    assert_eq!(b.len(), a.n);
    assert!(max_abs(b) > 0.0, "{scheme:?}: zero source term");

    // Symmetric by construction (a_ij = coef W(r_ij) both ways); only rounding may differ,
    // and W(r_ij) is evaluated from the same distance both ways, so 1e-12 relative is ample.
    let asym = a.asymmetry();
    assert!(asym < 1e-12, "{scheme:?}: matrix asymmetry {asym:e}");

    // exact solution
    let mut x_direct = vec![0.0; a.n];
    let rep = cholesky_solve(a, b, &mut x_direct).expect("the matrix is SPD");
    assert!(
        rep.residual < 1e-10,
        "{scheme:?}: Cholesky residual {:e}",
        rep.residual
    );
    let scale = max_abs(&x_direct);
    assert!(scale > 0.0);

    // CG to a relative residual 1e-12 from a zero start. The error is bounded by
    // cond(A) * residual; the condition number of this Laplacian on ~60 x 12 particles is of
    // order 1e3, so the solutions must agree to ~1e-9 relative: 1e-8 leaves a margin of 10.
    let ids: Vec<u32> = (0..a.n as u32).collect();
    let mut params = SolverParams {
        kind: SolverKind::CgJacobi,
        tolerance: 1e-12,
        max_iterations: 20_000,
        ..SolverParams::default()
    };
    for kind in [SolverKind::CgJacobi, SolverKind::CgAmg, SolverKind::CgSa] {
        params.kind = kind;
        let mut x_cg = vec![0.0; a.n];
        let rep = Solver::default()
            .solve(&params, &SlicedMatrix::from(a), b, &mut x_cg, &ids)
            .expect("CG converges");
        assert!(
            rep.residual <= 1e-12,
            "{scheme:?} {kind:?}: CG reported residual {:e}",
            rep.residual
        );
        let true_res = residual(a, b, &x_cg);
        assert!(
            true_res < 1e-11,
            "{scheme:?} {kind:?}: CG true residual {true_res:e}"
        );
        let diff = x_cg
            .iter()
            .zip(&x_direct)
            .fold(0.0f64, |m, (c, d)| m.max((c - d).abs()));
        assert!(
            diff / scale < 1e-8,
            "{scheme:?} {kind:?}: max |x_cg - x_direct| / max |x_direct| = {:e} ({} CG iterations)",
            diff / scale,
            rep.iterations
        );
        eprintln!(
            "{scheme:?} {kind:?}: {} unknowns, asymmetry {asym:e}, CG {} iterations, max |x_cg - x_direct| / max |x_direct| = {:e}",
            a.n,
            rep.iterations,
            diff / scale
        );
    }
    params.kind = SolverKind::CgJacobi;

    // the free function, warm-started from the direct solution, stays there
    let mut x_warm = x_direct.clone();
    let mut jacobi = Jacobi::default();
    jacobi.setup(a).expect("positive diagonal");
    let rep = conjugate_gradient(
        a,
        b,
        &mut x_warm,
        &params,
        &mut jacobi,
        &mut Default::default(),
    )
    .expect("CG converges");
    let diff = x_warm
        .iter()
        .zip(&x_direct)
        .fold(0.0f64, |m, (c, d)| m.max((c - d).abs()));
    assert!(
        diff / scale < 1e-8,
        "{scheme:?}: warm-started CG moved by {:e} in {} iterations",
        diff / scale,
        rep.iterations
    );

    // the Direct backend of Solver is the Cholesky solve
    let mut x_backend = vec![0.0; a.n];
    let direct = SolverParams {
        kind: SolverKind::Direct,
        ..params
    };
    Solver::default()
        .solve(&direct, &SlicedMatrix::from(a), b, &mut x_backend, &ids)
        .expect("direct solve");
    assert_eq!(
        x_backend, x_direct,
        "{scheme:?}: Solver with kind Direct differs from cholesky_solve"
    );
}

/// Default scheme: extrapolated wall pressure (every solid near fluid carries a row).
#[test]
fn default_scheme_matrix_is_symmetric_and_cg_matches_cholesky() {
    check(Scheme::Default);
}

/// The paper's scheme: wall particles solved, dummies excluded.
#[test]
fn paper_scheme_matrix_is_symmetric_and_cg_matches_cholesky() {
    check(Scheme::Paper);
}

/// Koshizuka's textbook scheme: quasi-compressibility adds rho kappa / dt^2 to the fluid diagonal.
#[test]
fn textbook_scheme_matrix_is_symmetric_and_cg_matches_cholesky() {
    check(Scheme::Textbook);
}

/// The pressure stored on the particles after a step is the solution of the system left in
/// the buffers (clamped at zero for fluid, the default), to the solver's tolerance: with the
/// default CG tolerance 1e-8 relative residual and cond(A) ~ 1e3, 1e-4 relative to the largest
/// pressure is a safe bound.
#[test]
fn particle_pressure_is_the_solution_of_the_system() {
    let sim = advanced(Scheme::Default, 5);
    let a = &csr(&sim.pressure.matrix);
    let mut x = vec![0.0; a.n];
    cholesky_solve(a, &sim.pressure.rhs, &mut x).expect("SPD");
    let scale = max_abs(&x);
    let p = &sim.particles;
    for (u, &i) in sim.pressure.particle.iter().enumerate() {
        let i = i as usize;
        let want = if p.kind[i] == mps::particles::Kind::Fluid {
            x[u].max(0.0)
        } else {
            x[u]
        };
        assert!(
            (p.pressure[i] - want).abs() <= 1e-4 * scale,
            "particle {i}: pressure {} vs solution {want} (scale {scale})",
            p.pressure[i]
        );
    }
    // every unknown is a non-surface carrier, and vice versa
    for i in 0..p.len() {
        let is_unknown = sim.pressure.unknown[i] != u32::MAX;
        assert_eq!(is_unknown, p.carrier[i] && !p.surface[i], "particle {i}");
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Our smoothed-aggregation V-cycle on the real matrix, coarsened to a few levels: symmetric
/// (<M r1, r2> = <r1, M r2> to 1e-9 relative: the entries are stored in single precision, so
/// A P and each coarse matrix are symmetric to an entry's rounding, 6e-8, and the cycle here
/// to 9e-11; 1e-16 in double precision), and CG with it converges to 1e-8 and matches the
/// Cholesky solve to 1e-8 relative to the largest pressure.
#[test]
fn smoothed_aggregation_cycle_is_symmetric_and_cg_sa_matches_cholesky() {
    for scheme in [Scheme::Default, Scheme::Paper] {
        let sim = advanced(scheme, 5);
        let a = &csr(&sim.pressure.matrix);
        let b = &sim.pressure.rhs;
        let settings = SaSettings {
            coarse_size: 40,
            ..SaSettings::default()
        };
        let mut sa = SmoothedAggregation::default();
        sa.build(a, &settings).expect("a hierarchy");
        let sizes = sa.level_sizes().to_vec();
        assert!(sizes.len() >= 3, "{scheme:?}: levels {sizes:?}");
        // two fixed vectors, of mixed sign
        let r1: Vec<f64> = (0..a.n).map(|i| ((i * 7919) % 101) as f64 - 40.0).collect();
        let r2: Vec<f64> = (0..a.n)
            .map(|i| ((i * 104729) % 89) as f64 - 30.0)
            .collect();
        let (mut z1, mut z2) = (vec![0.0; a.n], vec![0.0; a.n]);
        let sliced = SlicedMatrix::from(a);
        sa.apply(&sliced, &r1, &mut z1);
        sa.apply(&sliced, &r2, &mut z2);
        let (p, q) = (dot(&z1, &r2), dot(&r1, &z2));
        let scale = dot(&z1, &z1).sqrt() * dot(&r2, &r2).sqrt();
        assert!(
            (p - q).abs() <= 1e-9 * scale,
            "{scheme:?}: <M r1, r2> = {p:e}, <r1, M r2> = {q:e}"
        );
        assert!(dot(&z1, &r1) > 0.0 && dot(&z2, &r2) > 0.0);

        let params = SolverParams {
            kind: SolverKind::CgSa,
            tolerance: 1e-8,
            ..SolverParams::default()
        };
        let mut x = vec![0.0; a.n];
        let rep = conjugate_gradient(
            a,
            b,
            &mut x,
            &params,
            &mut SaCycle {
                a: &sliced,
                sa: &mut sa,
            },
            &mut CgWork::default(),
        )
        .expect("CG converges");
        assert!(rep.residual <= 1e-8 && residual(a, b, &x) < 1e-8);
        let mut x_direct = vec![0.0; a.n];
        cholesky_solve(a, b, &mut x_direct).expect("SPD");
        let scale = max_abs(&x_direct);
        let diff = x
            .iter()
            .zip(&x_direct)
            .fold(0.0f64, |m, (c, d)| m.max((c - d).abs()));
        assert!(
            diff / scale < 1e-8,
            "{scheme:?}: max |x - x_direct| / max |x_direct| = {:e}",
            diff / scale
        );
        eprintln!(
            "{scheme:?}: levels {sizes:?}, asymmetry {:e}, CG {} iterations, difference {:e}",
            (p - q).abs() / scale,
            rep.iterations,
            diff / scale
        );
    }
}

/// CG iterations from a zero start to the tolerance of `params` with a fresh `Solver`.
fn iterations(params: &SolverParams, a: &CsrMatrix, b: &[f64]) -> usize {
    let mut x = vec![0.0; a.n];
    let rep = Solver::default()
        .solve(params, &SlicedMatrix::from(a), b, &mut x, &[])
        .expect("CG converges");
    assert!(residual(a, b, &x) <= 1.01 * params.tolerance);
    rep.iterations
}

/// In 3D the simulation's `cg-sa` (`auto`, with the 3D strength threshold `sa_theta_3d`)
/// converges on the real matrix of a 3D dam break within 2.5 times the iterations of
/// Ruge-Stueben (`cg-amg`; each of its cycles is far cheaper) and below 20 at 1e-8: 15 against 7
/// here with the particles in the builder's lattice order (the default order since stop 25;
/// the greedy aggregation follows the index order), 12 in the Morton order of stop 24. (With the 2D
/// threshold 0.08 the 3D interior has hardly a strong connection: the face neighbours sit at
/// 0.076 of sqrt(a_ii a_jj) on the lattice, and the solve took 55 iterations against 11 on the
/// 3D plate case, stop 22.)
#[test]
fn three_d_smoothed_aggregation_converges_like_ruge_stueben() {
    let a = 0.146;
    let l0 = a / 16.0;
    let case = mps::case::presets::dam_break_dim(3, a, l0, 10.0 * l0);
    let mut sim = Simulation::<3>::new(&case);
    for _ in 0..3 {
        let dt = sim.courant_dt();
        sim.advance(dt).expect("the dam break advances");
    }
    let params = sim.method.solver;
    assert_eq!(params.kind, SolverKind::CgSa);
    assert_eq!(params.sa_theta, SolverParams::default().sa_theta_3d);
    let (m, b) = (&csr(&sim.pressure.matrix), &sim.pressure.rhs);
    assert!(m.n > 4000, "{} unknowns", m.n);
    let sa = iterations(&params, m, b);
    let rs = iterations(
        &SolverParams {
            kind: SolverKind::CgAmg,
            ..params
        },
        m,
        b,
    );
    let flat = iterations(
        &SolverParams {
            sa_theta: SolverParams::default().sa_theta,
            ..params
        },
        m,
        b,
    );
    eprintln!(
        "3D, {} unknowns: cg-sa {sa} iterations (with the 2D threshold {flat}), cg-amg {rs}",
        m.n
    );
    assert!(
        sa < 20 && 2 * sa <= 5 * rs,
        "cg-sa {sa} against cg-amg {rs}"
    );
}
