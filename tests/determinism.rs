//! Results are identical to the last bit for 1 and 2 threads (issue 6): every reduction runs in
//! a fixed order, with the default solver (`auto`: `cg-sa`, CG preconditioned by our own
//! parallel smoothed-aggregation multigrid, in 2D also with three levels), with `cg-amg` (the
//! `algebra_linear` hierarchy) in 2D and 3D, and the particle reordering.
//! With `sa_max_reuse` above 1 the `cg-sa` hierarchy is carried over steps: when it is rebuilt
//! depends only on iteration counts, so on no thread count.

use mps::case::{Case, presets};
use mps::method::SolverKind;
use mps::pipeline::Simulation;

/// Run `steps` steps of `case` on a pool of `threads` threads; the final state as bits.
fn run<const D: usize>(case: &Case, threads: usize, steps: usize) -> (Vec<u64>, usize, usize) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool");
    pool.install(|| {
        let mut sim = Simulation::<D>::new(case);
        for _ in 0..steps {
            let dt = sim.courant_dt();
            sim.advance(dt).expect("a stable step");
        }
        let p = &sim.particles;
        let mut bits = vec![sim.time.to_bits()];
        for i in 0..p.len() {
            bits.extend(p.pos[i].iter().map(|v| v.to_bits()));
            bits.extend(p.vel[i].iter().map(|v| v.to_bits()));
            bits.push(p.pressure[i].to_bits());
        }
        (
            bits,
            sim.pressure.solver.amg.builds + sim.pressure.solver.sa.builds,
            sim.stats.ppe_iterations_sum,
        )
    })
}

/// Check `steps` steps on 1 and 2 threads; the hierarchies built.
fn check<const D: usize>(case: &Case, steps: usize) -> usize {
    let (one, builds, iterations) = run::<D>(case, 1, steps);
    let (two, _, _) = run::<D>(case, 2, steps);
    assert!(builds >= 1 && iterations > 0);
    let differ = one.iter().zip(&two).filter(|(a, b)| a != b).count();
    assert_eq!(one.len(), two.len());
    assert_eq!(differ, 0, "{D}D: {differ} of {} values differ", one.len());
    eprintln!(
        "{D}D: {} values identical after {steps} steps ({builds} hierarchies, {iterations} PPE iterations)",
        one.len()
    );
    builds
}

#[test]
fn dam_break_2d_is_bit_identical_on_1_and_2_threads() {
    // 3,200 fluid particles: several blocks of every parallel pass
    let a = 0.146;
    check::<2>(&presets::dam_break(a, a / 40.0), 60);
}

#[test]
fn dam_break_3d_is_bit_identical_on_1_and_2_threads() {
    let a = 0.146;
    let l0 = a / 12.0;
    // `auto`: cg-sa with the 3D threshold
    check::<3>(&presets::dam_break_dim(3, a, l0, 6.0 * l0), 30);
}

#[test]
fn dam_break_3d_with_ruge_stueben_is_bit_identical_on_1_and_2_threads() {
    let a = 0.146;
    let l0 = a / 12.0;
    let mut case = presets::dam_break_dim(3, a, l0, 6.0 * l0);
    case.method.solver.kind = SolverKind::CgAmg;
    check::<3>(&case, 30);
}

#[test]
fn dam_break_2d_with_three_sa_levels_is_bit_identical_on_1_and_2_threads() {
    let a = 0.146;
    let mut case = presets::dam_break(a, a / 40.0);
    // `auto`: cg-sa
    assert_eq!(case.method.solver.for_dimension(2).kind, SolverKind::CgSa);
    // a coarsest level small enough that the 2D case has three levels
    case.method.solver.sa_coarse_size = 100;
    check::<2>(&case, 60);
    // and with the hierarchy carried over steps (at most 10)
    case.method.solver.sa_max_reuse = 10;
    let builds = check::<2>(&case, 60);
    assert!(
        (6..60).contains(&builds),
        "{builds} hierarchies in 60 steps"
    );
}

#[test]
fn dam_break_2d_with_cg_amg_is_bit_identical_on_1_and_2_threads() {
    let a = 0.146;
    let mut case = presets::dam_break(a, a / 40.0);
    case.method.solver.kind = SolverKind::CgAmg;
    check::<2>(&case, 60);
}
