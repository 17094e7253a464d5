//! Criterion micro-benchmarks of the hot kernels on a dam-break state (`dam-break-lobovsky`,
//! l0 = 0.005, about 8,900 particles, after 40 steps): neighbour search, pressure-equation
//! assembly, sparse matrix-vector product (CSR and the solvers' sliced form), and the pressure
//! solve with each backend.
//!
//! `cargo bench --bench kernels`

use criterion::{Criterion, criterion_group, criterion_main};
use mps::case::preset;
use mps::linsolve::{CsrMatrix, RowProducts, Solver, SparseRows};
use mps::method::SolverKind;
use mps::pipeline::Simulation;
use mps::step::pressure::PressureInputs;
use std::hint::black_box;

fn state() -> Simulation<2> {
    let case = preset("dam-break-lobovsky").expect("a preset");
    let mut sim = Simulation::<2>::new(&case);
    for _ in 0..40 {
        let dt = sim.courant_dt();
        sim.advance(dt).expect("a stable step");
    }
    sim
}

fn kernels(c: &mut Criterion) {
    let mut sim = state();
    let n = sim.particles.len();
    let mut g = c.benchmark_group(format!("dam-break {n} particles"));
    g.sample_size(20);

    let mut nb = sim.nb.clone();
    g.bench_function("neighbour search", |b| {
        b.iter(|| nb.rebuild(black_box(&sim.particles.pos)))
    });

    let dt = sim.courant_dt();
    let inputs = PressureInputs {
        rho: sim.rho,
        dt,
        gravity: sim.gravity,
        fixed_blocks: &[],
    };
    let mut system = sim.pressure.clone();
    g.bench_function("assembly", |b| {
        b.iter(|| {
            system.assemble_system(&sim.ops, &sim.nb, &mut sim.particles, &sim.method, inputs)
        })
    });

    let a = &system.matrix;
    let mut csr = CsrMatrix::default();
    a.to_csr(&mut csr);
    let x: Vec<f64> = (0..a.n()).map(|i| (i as f64).sin()).collect();
    let mut y = vec![0.0; a.n()];
    g.bench_function(
        format!("spmv csr ({} rows, {} entries)", a.n(), a.nnz()),
        |b| b.iter(|| csr.mul(black_box(&x), &mut y)),
    );
    g.bench_function("spmv sliced (SELL-4, the solvers' product)", |b| {
        b.iter(|| a.mul(black_box(&x), &mut y))
    });
    // the same product called from inside a pool, as the solvers call it: from outside,
    // each call also waits for a worker to wake (on one thread, most of the time measured)
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool");
        g.bench_function(format!("spmv sliced in a pool of {threads}"), |b| {
            b.iter_custom(|iters| {
                pool.install(|| {
                    let t = std::time::Instant::now();
                    for _ in 0..iters {
                        a.mul(black_box(&x), &mut y);
                    }
                    t.elapsed()
                })
            })
        });
    }

    let ids = system.particle.clone();
    for (name, kind) in [
        ("solve cg-jacobi", SolverKind::CgJacobi),
        ("solve cg-amg (hierarchy built)", SolverKind::CgAmg),
        ("solve cg-sa (hierarchy built)", SolverKind::CgSa),
        ("solve direct", SolverKind::Direct),
    ] {
        let mut params = sim.method.solver;
        params.kind = kind;
        params.amg_max_reuse = 1;
        let mut solver = Solver::default();
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut x = vec![0.0; a.n()];
                solver
                    .solve(&params, a, &system.rhs, &mut x, &ids)
                    .expect("converges")
            })
        });
    }
    g.finish();
}

// no plots: criterion's plotting backend needs a system font this machine need not have
criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = kernels
}
criterion_main!(benches);
