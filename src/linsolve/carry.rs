//! Carrying a preconditioner over later systems: a multigrid hierarchy built for the pressure
//! system of one step preconditions the systems of the next steps, whose unknowns are other
//! sets of the same particles.
//!
//! The unknowns are matched by particle identity. [`Carry::apply`] preconditions with the old
//! hierarchy as it is: with S the selection of the new unknowns that the old system knows and
//! D the diagonal of the others, z = S^T M_old S r + D^-1 r is symmetric positive definite
//! whenever M_old is, so CG stays valid; it only converges slower as the systems drift apart
//! (`cg-amg`). `cg-sa` refreshes the finest level instead (`multigrid/carried.rs`).
//! The hierarchy is rebuilt after `max` solves, at the solve after one that took more than
//! `growth` times the iterations of the solve that built it, or (with a `build_cost`) at the
//! solve after one that took at least the mean cost of the solves since the build, the build
//! counted as `build_cost` iterations: from there on a new hierarchy costs less per step than
//! carrying the old one (the renewal rule: with iterations that grow after a build, the mean
//! cost per step of a build and its carried solves is least when the hierarchy is renewed as
//! soon as a solve costs the mean). The schedule depends only on the iteration counts, so it is
//! the same for any number of threads.

use super::{CsrMatrix, SolveReport, SolverError, SparseRows};
use rayon::prelude::*;

const NONE: u32 = u32::MAX;

/// When a carried hierarchy is rebuilt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reuse {
    /// Rebuild at the latest after this many solves (1: every solve).
    pub max: usize,
    /// Rebuild once a solve takes more than this many times the build solve's iterations.
    pub growth: f64,
    /// The cost of a build in iterations of the solve; rebuild once a solve takes at least the
    /// mean cost per solve since the build, the build included (0: not this rule).
    pub build_cost: f64,
}

/// The map from the current unknowns to the ones a hierarchy was built for, and the
/// bookkeeping of its reuse.
#[derive(Debug, Clone, Default)]
pub struct Carry {
    /// Whether a hierarchy is held (and valid for `built_ids`).
    held: bool,
    /// Particle of each unknown of the hierarchy's system.
    built_ids: Vec<u32>,
    /// Unknown of the hierarchy's system of each particle (`NONE` if none).
    built_unknown: Vec<u32>,
    /// Hierarchy unknown of each current unknown (`NONE`: new, Jacobi there); empty when the
    /// current unknowns are the hierarchy's own.
    map: Vec<u32>,
    inv_diag: Vec<f64>,
    r_old: Vec<f64>,
    z_old: Vec<f64>,
    /// Iterations of the solve that built the hierarchy.
    base_iterations: usize,
    /// Solves with the hierarchy so far (0 before the first), and their iterations.
    solves_since_build: usize,
    iterations_since_build: usize,
    /// The last solve asked for a rebuild (its iterations grew, or it cost the mean).
    rebuild_due: bool,
    /// The current system is the one the hierarchy was built for.
    own: bool,
}

impl Carry {
    /// Whether the next solve must build a new hierarchy.
    pub fn stale(&self, reuse: Reuse) -> bool {
        !self.held || self.rebuild_due || self.solves_since_build >= reuse.max.max(1)
    }

    /// Forget the hierarchy: the next solve builds one.
    pub fn invalidate(&mut self) {
        self.held = false;
    }

    /// Whether the current solve uses the hierarchy of an earlier system.
    pub fn is_carried(&self) -> bool {
        self.held && !self.own
    }

    /// A hierarchy was built for the system whose unknown u is particle `ids[u]`.
    pub fn built(&mut self, ids: &[u32]) {
        self.held = true;
        self.own = true;
        self.rebuild_due = false;
        self.solves_since_build = 0;
        self.built_ids.clear();
        self.built_ids.extend_from_slice(ids);
        let particles = ids.iter().map(|&i| i as usize + 1).max().unwrap_or(0);
        self.index_built(particles);
        self.map.clear();
    }

    /// `built_unknown` from `built_ids`, for `particles` particles.
    fn index_built(&mut self, particles: usize) {
        self.built_unknown.clear();
        self.built_unknown.resize(particles, NONE);
        for (u, &i) in self.built_ids.iter().enumerate() {
            self.built_unknown[i as usize] = u as u32;
        }
    }

    /// The particles were renumbered (`new_of_old[old] = new`): follow them.
    pub fn renumber(&mut self, new_of_old: &[u32]) {
        for i in self.built_ids.iter_mut() {
            *i = new_of_old[*i as usize];
        }
        self.index_built(new_of_old.len());
    }

    /// Map the current unknowns (unknown u is particle `ids[u]`) to the held hierarchy's.
    pub fn carry(&mut self, ids: &[u32]) {
        self.own = false;
        self.map.clear();
        if ids == self.built_ids.as_slice() {
            return;
        }
        let built = &self.built_unknown;
        self.map.extend(
            ids.iter()
                .map(|&i| built.get(i as usize).copied().unwrap_or(NONE)),
        );
    }

    /// The hierarchy's unknown of each current unknown (`u32::MAX`: none); empty when the
    /// unknowns are the hierarchy's own.
    pub fn map(&self) -> &[u32] {
        &self.map
    }

    /// Prepare [`Carry::apply`] for the current matrix `a` (after [`Carry::carry`]).
    pub fn with_jacobi(&mut self, a: &CsrMatrix) {
        a.diagonal(&mut self.inv_diag);
        for d in self.inv_diag.iter_mut() {
            *d = if *d > 0.0 { 1.0 / *d } else { 0.0 };
        }
        self.r_old.clear();
        self.r_old.resize(self.built_ids.len(), 0.0);
        self.z_old.clear();
        self.z_old.resize(self.built_ids.len(), 0.0);
    }

    /// A solve with the hierarchy ended with `report`; `built`: the hierarchy was built for it.
    pub fn solved(&mut self, report: &SolveReport, built: bool, reuse: Reuse) {
        if built {
            self.base_iterations = report.iterations;
            self.iterations_since_build = 0;
        }
        self.solves_since_build += 1;
        self.iterations_since_build += report.iterations;
        let n = report.iterations as f64;
        let grown = n > reuse.growth * self.base_iterations.max(1) as f64;
        // the mean cost per solve of this hierarchy so far, its build included
        let mean = (reuse.build_cost + self.iterations_since_build as f64)
            / self.solves_since_build as f64;
        let renew = reuse.build_cost > 0.0 && !built && n >= mean;
        self.rebuild_due = grown || renew;
    }

    /// `z = S^T M_old S r + D^-1 r`, `inner` applying M_old on the hierarchy's unknowns.
    pub fn apply(
        &mut self,
        r: &[f64],
        z: &mut [f64],
        mut inner: impl FnMut(&[f64], &mut [f64]) -> Result<(), SolverError>,
    ) -> Result<(), SolverError> {
        if self.map.is_empty() {
            return inner(r, z);
        }
        self.r_old.iter_mut().for_each(|v| *v = 0.0);
        for (u, &o) in self.map.iter().enumerate() {
            if o != NONE {
                self.r_old[o as usize] = r[u];
            }
        }
        inner(&self.r_old, &mut self.z_old)?;
        let (map, z_old, inv) = (&self.map, &self.z_old, &self.inv_diag);
        z.par_iter_mut()
            .enumerate()
            .with_min_len(1024)
            .for_each(|(u, zu)| {
                let o = map[u];
                *zu = if o != NONE {
                    z_old[o as usize]
                } else {
                    r[u] * inv[u]
                };
            });
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The solves after each build whose iterations `iterations(k)` (k = 0: the build's own
    /// solve) give, run for `steps` solves: the steps at which a hierarchy is built.
    fn builds(reuse: Reuse, steps: usize, iterations: impl Fn(usize) -> usize) -> Vec<usize> {
        let mut c = Carry::default();
        let mut at = vec![];
        let mut since = 0;
        for step in 0..steps {
            let built = c.stale(reuse);
            if built {
                c.built(&[0, 1, 2]);
                at.push(step);
                since = 0;
            } else {
                c.carry(&[0, 1, 2]);
            }
            let report = SolveReport {
                iterations: iterations(since),
                residual: 0.0,
            };
            c.solved(&report, built, reuse);
            since += 1;
        }
        at
    }

    /// The renewal rule: with iterations growing by e a solve after a build that costs B, the
    /// mean cost per solve is least for a cycle of about sqrt(2 B / e) solves. Here 10 + 2k
    /// iterations at the k-th solve after the build (k = 0: the build's own) and B = 25: solve
    /// 4 (18) is still below the mean so far (25 + 10 + 12 + 14 + 16 + 18) / 5 = 19, solve 5
    /// (20) is above (115 / 6 = 19.2), so the next solve builds. The rule sees a solve's cost
    /// only after it, so it renews at most one solve after the best cycle (5 solves, mean 19).
    #[test]
    fn the_renewal_rule_rebuilds_when_a_solve_costs_the_mean() {
        let reuse = Reuse {
            max: 100,
            growth: 100.0,
            build_cost: 25.0,
        };
        let at = builds(reuse, 20, |k| 10 + 2 * k);
        // built at 0, solves 1-5 carried, the solve after solve 5 builds: a cycle of 6 solves
        assert_eq!(at, vec![0, 6, 12, 18]);
        // brute force: the cycle of least mean cost per solve is 5 solves (mean 19), one
        // shorter than the rule's, whose mean (19.2) is within 1 % of it
        let mean =
            |len: usize| (25 + (0..len).map(|k| 10 + 2 * k).sum::<usize>()) as f64 / len as f64;
        let best = (1..20)
            .min_by(|&a, &b| mean(a).total_cmp(&mean(b)))
            .unwrap();
        assert_eq!(best, 5);
        assert!(mean(6) < 1.01 * mean(best));
    }

    /// A jump after the build that then stays flat never pays for a new build: only `max`
    /// rebuilds. Without a build cost the rule is off, and the growth rule alone decides.
    #[test]
    fn a_flat_carried_cost_is_carried_to_the_cap_and_no_cost_leaves_the_growth_rule() {
        let flat = |k: usize| if k == 0 { 13 } else { 21 };
        let reuse = Reuse {
            max: 10,
            growth: 100.0,
            build_cost: 25.0,
        };
        assert_eq!(builds(reuse, 25, flat), vec![0, 10, 20]);
        let growth_only = Reuse {
            max: 10,
            growth: 1.5,
            build_cost: 0.0,
        };
        // 21 > 1.5 x 13: every carried solve asks for a build
        assert_eq!(builds(growth_only, 6, flat), vec![0, 2, 4]);
    }
}
