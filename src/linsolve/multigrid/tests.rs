//! The V-cycle on 2D Poisson matrices: symmetric, CG with it matches the direct solve, the
//! iterations hardly grow with the grid, the same bits on 1 and 2 threads, typed errors; a
//! hierarchy carried over to a later system stays a symmetric positive definite, effective cycle
//! and is rebuilt on schedule.

use super::*;
use crate::linsolve::{
    CgWork, CsrMatrix, Entry, RowProducts, cholesky_solve, conjugate_gradient, det_dot,
};
use crate::method::{SolverKind, SolverParams};

/// The 5-point Laplacian on an m x m grid with Dirichlet boundaries (4 on the diagonal).
pub(crate) fn poisson(m: usize) -> CsrMatrix {
    let mut a = CsrMatrix {
        n: m * m,
        row_start: vec![0],
        ..Default::default()
    };
    for y in 0..m {
        for x in 0..m {
            let i = y * m + x;
            let mut push = |j: usize, v: f64| {
                a.col.push(j as u32);
                a.val.push(v as Entry);
            };
            if y > 0 {
                push(i - m, -1.0);
            }
            if x > 0 {
                push(i - 1, -1.0);
            }
            push(i, 4.0);
            if x + 1 < m {
                push(i + 1, -1.0);
            }
            if y + 1 < m {
                push(i + m, -1.0);
            }
            a.row_start.push(a.col.len());
        }
    }
    a
}

/// Deterministic pseudo-random numbers in [0, 1).
fn noise(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        })
        .collect()
}

fn params() -> SolverParams {
    SolverParams {
        kind: SolverKind::CgSa,
        ..SolverParams::default()
    }
}

/// <M r1, r2> against <r1, M r2>, relative.
pub(crate) fn cycle_asymmetry(a: &CsrMatrix, s: &SaSettings) -> f64 {
    let mut sa = SmoothedAggregation::default();
    sa.build(a, s).expect("a hierarchy");
    let (r1, r2) = (noise(a.n, 1), noise(a.n, 2));
    let (mut z1, mut z2) = (vec![0.0; a.n], vec![0.0; a.n]);
    let sliced = SlicedMatrix::from(a);
    sa.apply(&sliced, &r1, &mut z1);
    sa.apply(&sliced, &r2, &mut z2);
    let (p, q) = (det_dot(&z1, &r2), det_dot(&r1, &z2));
    assert!(p > 0.0 && det_dot(&z1, &r1) > 0.0);
    (p - q).abs() / p.abs().max(q.abs())
}

/// CG iterations with the V-cycle to 1e-8, and the largest difference from the direct solve
/// relative to the largest |x|.
pub(crate) fn cg_against_direct(a: &CsrMatrix, b: &[f64]) -> (usize, f64) {
    let p = params();
    let mut sa = SmoothedAggregation::default();
    sa.build(a, &(&p).into()).expect("a hierarchy");
    let mut x = vec![0.0; a.n];
    let sliced = SlicedMatrix::from(a);
    let rep = conjugate_gradient(
        a,
        b,
        &mut x,
        &p,
        &mut SaCycle {
            a: &sliced,
            sa: &mut sa,
        },
        &mut CgWork::default(),
    )
    .expect("CG converges");
    assert!(rep.residual <= 1e-8);
    let mut xd = vec![0.0; a.n];
    cholesky_solve(a, b, &mut xd).expect("SPD");
    let scale = xd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = x
        .iter()
        .zip(&xd)
        .fold(0.0f64, |m, (u, v)| m.max((u - v).abs()));
    (rep.iterations, diff / scale)
}

#[test]
fn v_cycle_is_symmetric_on_poisson() {
    let a = poisson(100);
    let asym = cycle_asymmetry(&a, &SaSettings::default());
    // the entries are stored in single precision, so A P, and with it each coarse matrix, is
    // symmetric only to the rounding of an entry (6e-8): the cycle to 4e-12 here (1e-16
    // with entries in double precision)
    assert!(asym < 5e-11, "asymmetry {asym:e}");
}

#[test]
fn hierarchy_coarsens_to_a_dense_level() {
    let a = poisson(100);
    let mut sa = SmoothedAggregation::default();
    let s = SaSettings::default();
    sa.build(&a, &s).expect("a hierarchy");
    let sizes = sa.level_sizes().to_vec();
    assert!(sizes.len() >= 2, "{sizes:?}");
    assert!(*sizes.last().unwrap() <= s.coarse_size, "{sizes:?}");
    assert!(sizes.windows(2).all(|w| w[1] < w[0]), "{sizes:?}");
    // a rebuild reuses the buffers and gives the same hierarchy
    sa.build(&a, &s).expect("a hierarchy");
    assert_eq!(sa.level_sizes(), &sizes[..]);
}

#[test]
fn cg_with_the_v_cycle_matches_the_direct_solve() {
    let a = poisson(100);
    let b = noise(a.n, 3);
    let (it, diff) = cg_against_direct(&a, &b);
    assert!(diff < 1e-8, "{it} iterations, difference {diff:e}");
    assert!(it < 30, "{it} iterations");
}

#[test]
fn iterations_grow_little_with_the_grid() {
    let mut its = Vec::new();
    for m in [50, 200] {
        let a = poisson(m);
        let b = vec![1.0; a.n];
        let mut x = vec![0.0; a.n];
        let rep = crate::linsolve::Solver::default()
            .solve(&params(), &SlicedMatrix::from(&a), &b, &mut x, &[])
            .expect("CG converges");
        its.push(rep.iterations);
    }
    assert!(
        (its[1] as f64) < 1.5 * its[0] as f64,
        "iterations 50x50 -> 200x200: {its:?}"
    );
}

#[test]
fn one_and_two_threads_give_the_same_bits() {
    let a = poisson(120);
    let b = noise(a.n, 4);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a pool");
        pool.install(|| {
            let mut x = vec![0.0; a.n];
            crate::linsolve::Solver::default()
                .solve(&params(), &SlicedMatrix::from(&a), &b, &mut x, &[])
                .expect("CG converges");
            x.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        })
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn a_non_positive_diagonal_is_an_error() {
    let mut a = poisson(30);
    let i = a.row_start[40]
        + a.col[a.row_start[40]..a.row_start[41]]
            .iter()
            .position(|&c| c == 40)
            .unwrap();
    a.val[i] = -1.0;
    let mut sa = SmoothedAggregation::default();
    let err = sa.build(&a, &SaSettings::default()).unwrap_err();
    assert!(matches!(err, SolverError::NotPositiveDefinite(_)), "{err}");
}

#[test]
fn an_indefinite_coarsest_matrix_is_an_error() {
    // small enough to be the coarsest level: the Cholesky factor fails
    let mut a = poisson(10);
    for y in 0..a.n {
        for p in a.row_start[y]..a.row_start[y + 1] {
            if a.col[p] as usize != y {
                a.val[p] = -3.0;
            }
        }
    }
    let mut sa = SmoothedAggregation::default();
    let err = sa.build(&a, &SaSettings::default()).unwrap_err();
    assert!(matches!(err, SolverError::NotPositiveDefinite(_)), "{err}");
}

/// The system of a later step: the unknowns of `a` (particle `u`) but those at `removed`
/// (now free-surface particles), and the rows scaled as S A S with S = 1 + 0.05 noise (the
/// particles moved); `renamed` unknowns are given new particle numbers (particles that were
/// not unknowns before).
fn later_system(
    a: &CsrMatrix,
    removed: impl Fn(usize) -> bool,
    renamed: impl Fn(usize) -> bool,
) -> (CsrMatrix, Vec<u32>) {
    let keep: Vec<usize> = (0..a.n).filter(|&i| !removed(i)).collect();
    let mut new_of = vec![u32::MAX; a.n];
    for (u, &i) in keep.iter().enumerate() {
        new_of[i] = u as u32;
    }
    let s = noise(a.n, 9);
    let mut b = CsrMatrix {
        n: keep.len(),
        row_start: vec![0],
        ..Default::default()
    };
    for &i in &keep {
        for q in a.row_start[i]..a.row_start[i + 1] {
            let j = a.col[q] as usize;
            if new_of[j] != u32::MAX {
                b.col.push(new_of[j]);
                let v = f64::from(a.val[q]) * (1.0 + 0.05 * s[i]) * (1.0 + 0.05 * s[j]);
                b.val.push(v as Entry);
            }
        }
        b.row_start.push(b.col.len());
    }
    let ids = keep
        .iter()
        .map(|&i| {
            if renamed(i) {
                (a.n + i) as u32
            } else {
                i as u32
            }
        })
        .collect();
    (b, ids)
}

/// A solve whose hierarchy, built for the system of `poisson(m)`, was carried to a later one
/// (a free surface moved down two rows, a column of new unknowns, the rest moved).
struct CarriedSolve {
    params: SolverParams,
    solver: crate::linsolve::Solver,
    /// The later system: matrix, particles, right-hand side, solution, report.
    a2: CsrMatrix,
    ids2: Vec<u32>,
    b2: Vec<f64>,
    x2: Vec<f64>,
    report: crate::linsolve::SolveReport,
}

fn carried_solve(m: usize) -> CarriedSolve {
    let a = poisson(m);
    let ids: Vec<u32> = (0..a.n as u32).collect();
    let (a2, ids2) = later_system(&a, |i| i / m >= m - 2, |i| i % m == 40);
    let params = SolverParams {
        sa_max_reuse: 10,
        sa_rebuild_growth: 100.0,
        ..params()
    };
    let mut solver = crate::linsolve::Solver::default();
    let mut x = vec![0.0; a.n];
    solver
        .solve(
            &params,
            &SlicedMatrix::from(&a),
            &noise(a.n, 5),
            &mut x,
            &ids,
        )
        .expect("CG converges");
    let b2 = noise(a2.n, 6);
    let mut x2 = vec![0.0; a2.n];
    let report = solver
        .solve(&params, &SlicedMatrix::from(&a2), &b2, &mut x2, &ids2)
        .expect("CG converges with the carried hierarchy");
    assert_eq!(solver.sa.builds, 1, "the hierarchy was carried");
    CarriedSolve {
        params,
        solver,
        a2,
        ids2,
        b2,
        x2,
        report,
    }
}

#[test]
fn a_carried_hierarchy_preconditions_a_later_system() {
    let CarriedSolve {
        params: p,
        mut solver,
        a2,
        ids2,
        b2,
        x2,
        report: carried,
    } = carried_solve(80);
    assert!(carried.residual <= 1e-8);
    let mut xd = vec![0.0; a2.n];
    cholesky_solve(&a2, &b2, &mut xd).expect("SPD");
    let scale = xd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let diff = x2
        .iter()
        .zip(&xd)
        .fold(0.0f64, |m, (u, v)| m.max((u - v).abs()));
    assert!(
        diff / scale < 1e-7,
        "difference from the direct solve {:e}",
        diff / scale
    );
    // it stays a good multigrid cycle: at most 1.5 times the iterations of a hierarchy built
    // for the new system (14 against 11 here; 24 if the new unknowns had no coarse correction)
    let mut xf = vec![0.0; a2.n];
    let own = crate::linsolve::Solver::default()
        .solve(&p, &SlicedMatrix::from(&a2), &b2, &mut xf, &ids2)
        .expect("CG converges");
    assert!(
        2 * carried.iterations <= 3 * own.iterations,
        "iterations: own hierarchy {}, carried {}",
        own.iterations,
        carried.iterations
    );
    // the carried cycle is symmetric positive definite (CG's requirement)
    let (r1, r2) = (noise(a2.n, 7), noise(a2.n, 8));
    let (mut z1, mut z2) = (vec![0.0; a2.n], vec![0.0; a2.n]);
    let sliced = SlicedMatrix::from(&a2);
    let mut cycle = SaCycle {
        a: &sliced,
        sa: &mut solver.sa,
    };
    cycle.apply(&r1, &mut z1).unwrap();
    cycle.apply(&r2, &mut z2).unwrap();
    let (pq, qp) = (det_dot(&z1, &r2), det_dot(&r1, &z2));
    assert!(det_dot(&z1, &r1) > 0.0 && det_dot(&z2, &r2) > 0.0);
    assert!(
        // (to the rounding of the stored entries, as in `v_cycle_is_symmetric_on_poisson`)
        (pq - qp).abs() < 5e-11 * pq.abs().max(qp.abs()),
        "asymmetry {pq} {qp}"
    );
}

#[test]
fn the_hierarchy_is_rebuilt_after_max_reuse_solves_or_when_iterations_grow() {
    let a = poisson(60);
    let ids: Vec<u32> = (0..a.n as u32).collect();
    let b = noise(a.n, 10);
    let solve_n = |p: &SolverParams, n: usize| {
        let mut solver = crate::linsolve::Solver::default();
        for _ in 0..n {
            let mut x = vec![0.0; a.n];
            solver
                .solve(p, &SlicedMatrix::from(&a), &b, &mut x, &ids)
                .expect("CG converges");
        }
        solver.sa.builds
    };
    let p = |max, growth| SolverParams {
        sa_max_reuse: max,
        sa_rebuild_growth: growth,
        ..params()
    };
    assert_eq!(solve_n(&p(1, 1.5), 5), 5, "a new hierarchy every solve");
    assert_eq!(solve_n(&p(3, 100.0), 7), 3, "solves 1, 4 and 7 build");
    // the same system from zero takes the same iterations: no growth, only the cap
    assert_eq!(solve_n(&p(100, 1.0), 6), 1);
    // without identities nothing is carried
    let mut solver = crate::linsolve::Solver::default();
    for _ in 0..3 {
        let mut x = vec![0.0; a.n];
        solver
            .solve(&p(10, 1.5), &SlicedMatrix::from(&a), &b, &mut x, &[])
            .expect("CG converges");
    }
    assert_eq!(solver.sa.builds, 3);
}

/// z and r.z of `m.apply_dot`: the bits of `m.apply` and of the dot product after it; and
/// where `m` has a pointwise start (`started`: whether it must), the same from
/// `m.apply_dot_from` on z holding that start.
fn dot_on_the_way(m: &mut dyn Preconditioner, r: &[f64], started: bool) {
    let (mut z1, mut z2) = (vec![0.0; r.len()], vec![0.0; r.len()]);
    m.apply(r, &mut z1).unwrap();
    let mut partial = Vec::new();
    let dot = m.apply_dot(r, &mut z2, &mut partial).unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&z1), bits(&z2));
    let want = crate::linsolve::reduce::blocks_dot(r, &z1, &mut Vec::new());
    assert_eq!(dot.to_bits(), want.to_bits());
    let start = m.pointwise_start().map(|(d, t)| {
        r.iter()
            .zip(d)
            .map(|(ri, di)| di * ri * t)
            .collect::<Vec<_>>()
    });
    assert_eq!(start.is_some(), started);
    if let Some(mut z3) = start {
        let dot3 = m.apply_dot_from(r, &mut z3, &mut partial).unwrap();
        assert_eq!(bits(&z1), bits(&z3));
        assert_eq!(dot3.to_bits(), want.to_bits());
    }
}

#[test]
fn the_cycles_first_and_last_passes_may_be_made_by_cgs_own() {
    let m = 80;
    let a = poisson(m);
    let sliced = SlicedMatrix::from(&a);
    let r = noise(a.n, 11);
    // a hierarchy of its own, with the smoother of degree 1 (the default) and of degree 3
    for degree in [1, 3] {
        let s = SaSettings {
            degree,
            ..SaSettings::default()
        };
        let mut sa = SmoothedAggregation::default();
        sa.build(&a, &s).expect("a hierarchy");
        assert!(sa.used >= 2, "levels {:?}", sa.sizes);
        dot_on_the_way(
            &mut SaCycle {
                a: &sliced,
                sa: &mut sa,
            },
            &r,
            degree == 1,
        );
    }
    // a carried hierarchy with new unknowns (its restriction gathers)
    let mut c = carried_solve(m);
    let sliced2 = SlicedMatrix::from(&c.a2);
    dot_on_the_way(
        &mut SaCycle {
            a: &sliced2,
            sa: &mut c.solver.sa,
        },
        &noise(c.a2.n, 12),
        true,
    );
    // Jacobi
    let mut jacobi = crate::linsolve::Jacobi::default();
    jacobi.setup(&sliced).unwrap();
    dot_on_the_way(&mut jacobi, &r, false);
}

#[test]
fn the_restriction_makes_the_next_levels_smoothing_from_zero_on_its_way() {
    let a = poisson(80);
    let mut sa = SmoothedAggregation::default();
    sa.build(&a, &SaSettings::default()).expect("a hierarchy");
    let (first, rest) = sa.levels[..sa.used].split_at_mut(1);
    let lv = &mut first[0];
    let res = noise(a.n, 13);
    assert!(super::cycle::restrict(
        &lv.r, &res, &mut lv.bc, &mut lv.xc, rest
    ));
    let mut bc = vec![0.0; lv.bc.len()];
    lv.r.mul(&res, &mut bc);
    let mut xc = vec![0.0; bc.len()];
    rest[0].smoother.smooth(&lv.ac, &bc, &mut xc, true);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&lv.bc), bits(&bc));
    assert_eq!(bits(&lv.xc), bits(&xc));
}

#[test]
fn a_visit_order_that_is_not_a_permutation_is_ignored() {
    let a = poisson(40);
    let s = SaSettings::default();
    let r = noise(a.n, 5);
    let apply = |sa: &mut SmoothedAggregation| {
        let mut z = vec![0.0; a.n];
        sa.apply(&SlicedMatrix::from(&a), &r, &mut z);
        (sa.level_sizes().to_vec(), z)
    };
    let mut sa = SmoothedAggregation::default();
    sa.build(&a, &s).expect("a hierarchy");
    let index = apply(&mut sa);
    // a repeated unknown, one out of range, one too few: the index order
    let mut repeated: Vec<u32> = (0..a.n as u32).collect();
    repeated[7] = 3;
    let mut beyond: Vec<u32> = (0..a.n as u32).collect();
    beyond[9] = a.n as u32;
    let short: Vec<u32> = (0..a.n as u32 - 1).collect();
    for visit in [repeated, beyond, short] {
        sa.build_in_order(&a, &s, &visit).expect("a hierarchy");
        assert_eq!(apply(&mut sa), index);
    }
    // a permutation is taken (backwards: another hierarchy)
    let backwards: Vec<u32> = (0..a.n as u32).rev().collect();
    sa.build_in_order(&a, &s, &backwards).expect("a hierarchy");
    assert_ne!(apply(&mut sa).1, index.1);
}
