//! What a checkpoint holds: the case it belongs to, the simulation's whole evolving state (the
//! particles with their pressures, the warm start of the next solve; the neighbour list of the
//! last step, on which the next step's predictor works; the clock and the running totals) and
//! the run's progress (position in the output schedule, every probe's rows and state, the
//! snapshots written, the warnings, the wall time spent). The bodies' motions are functions of
//! the time only and are rebuilt from the case. Everything a step reads is restored to the last
//! bit, so a restarted run continues exactly as the uninterrupted run.

use super::codec::{DecodeError, Decoder, Encoder};
use crate::linsolve::SolveReport;
use crate::particles::{Kind, Particles};
use crate::pipeline::{RunStats, Simulation};

/// The evolving state of a [`Simulation`], as saved.
#[derive(Debug, Clone)]
pub struct SavedSim<const D: usize> {
    pub time: f64,
    pub step: usize,
    pub stats: RunStats,
    pub last_solve: SolveReport,
    pub particles: Particles<D>,
    pub nb_start: Vec<usize>,
    pub nb_j: Vec<u32>,
    pub nb_r: Vec<f32>,
}

/// Where a run stands in its schedule, as saved.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunProgress {
    pub n_probe: usize,
    pub n_out: usize,
    pub n_shot: usize,
    /// Wall time of the run so far (s).
    pub elapsed_s: f64,
    /// Snapshots written: (time, file relative to the run folder).
    pub snapshots: Vec<(f64, String)>,
    pub warnings: Vec<String>,
    /// Every probe's rows: (time, values).
    pub history: Vec<Vec<(f64, Vec<f64>)>>,
    /// Every probe's own state ([`crate::probes::Probe::state`]).
    pub probe_states: Vec<Vec<f64>>,
}

/// A whole checkpoint: the resolved case (TOML), its dimension, the state, the progress.
#[derive(Debug, Clone)]
pub struct Checkpoint<const D: usize> {
    pub case_toml: String,
    pub sim: SavedSim<D>,
    pub progress: RunProgress,
}

fn kind_of(v: u8) -> Result<Kind, DecodeError> {
    match v {
        0 => Ok(Kind::Fluid),
        1 => Ok(Kind::Wall),
        2 => Ok(Kind::Dummy),
        3 => Ok(Kind::Spilled),
        _ => Err(DecodeError(format!("unknown particle kind {v}"))),
    }
}

/// The dimension and case of a payload, read without decoding the rest.
pub fn peek(payload: &[u8]) -> Result<(u8, String), DecodeError> {
    let mut d = Decoder::new(payload);
    Ok((d.u8()?, d.str()?))
}

/// Serialise the checkpoint of `sim` in `case_toml` with `progress`.
pub fn encode<const D: usize>(
    case_toml: &str,
    sim: &Simulation<D>,
    progress: &RunProgress,
) -> Vec<u8> {
    let mut e = Encoder::default();
    e.u8(D as u8);
    e.str(case_toml);
    e.f64(sim.time);
    e.usize(sim.step);
    let s = &sim.stats;
    e.usizes(&[
        s.solves,
        s.ppe_iterations_sum,
        s.ppe_iterations_max,
        s.collisions,
        s.isolated_marked,
        s.wall_clearances,
    ]);
    e.usize(sim.last_solve.iterations);
    e.f64(sim.last_solve.residual);
    let p = &sim.particles;
    e.vectors(&p.pos);
    e.vectors(&p.vel);
    e.bytes_of(&p.kind.iter().map(|&k| k as u8).collect::<Vec<_>>());
    e.i32s(&p.body);
    e.vectors(&p.normal);
    e.f64s(&p.pressure);
    e.f64s(&p.n);
    e.bytes_of(&p.surface.iter().map(|&b| b as u8).collect::<Vec<_>>());
    e.bytes_of(&p.carrier.iter().map(|&b| b as u8).collect::<Vec<_>>());
    e.usizes(&sim.nb.start);
    e.u32s(&sim.nb.j);
    e.f32s(&sim.nb.r);
    e.usizes(&[progress.n_probe, progress.n_out, progress.n_shot]);
    e.f64(progress.elapsed_s);
    e.usize(progress.snapshots.len());
    for (t, f) in &progress.snapshots {
        e.f64(*t);
        e.str(f);
    }
    e.usize(progress.warnings.len());
    for w in &progress.warnings {
        e.str(w);
    }
    e.usize(progress.history.len());
    for rows in &progress.history {
        e.usize(rows.len());
        for (t, v) in rows {
            e.f64(*t);
            e.f64s(v);
        }
    }
    e.usize(progress.probe_states.len());
    for s in &progress.probe_states {
        e.f64s(s);
    }
    e.bytes
}

/// Read a payload written by [`encode`] for dimension D.
pub fn decode<const D: usize>(payload: &[u8]) -> Result<Checkpoint<D>, DecodeError> {
    let mut d = Decoder::new(payload);
    let dim = d.u8()?;
    if dim as usize != D {
        return Err(DecodeError(format!(
            "a {dim}D checkpoint, the case is {D}D"
        )));
    }
    let case_toml = d.str()?;
    let time = d.f64()?;
    let step = d.usize()?;
    let s = d.usizes()?;
    // five before the wall clearance was counted
    if !(5..=6).contains(&s.len()) {
        return Err(DecodeError("bad run statistics".into()));
    }
    let stats = RunStats {
        solves: s[0],
        ppe_iterations_sum: s[1],
        ppe_iterations_max: s[2],
        collisions: s[3],
        isolated_marked: s[4],
        wall_clearances: s.get(5).copied().unwrap_or(0),
    };
    let last_solve = SolveReport {
        iterations: d.usize()?,
        residual: d.f64()?,
    };
    let pos = d.vectors::<D>()?;
    let vel = d.vectors::<D>()?;
    let kind = d
        .bytes_of()?
        .into_iter()
        .map(kind_of)
        .collect::<Result<Vec<_>, _>>()?;
    let body = d.i32s()?;
    let normal = d.vectors::<D>()?;
    let pressure = d.f64s()?;
    let n = d.f64s()?;
    let surface = d.bytes_of()?.into_iter().map(|b| b != 0).collect();
    let carrier = d.bytes_of()?.into_iter().map(|b| b != 0).collect();
    let particles = Particles {
        pos,
        vel,
        kind,
        body,
        normal,
        pressure,
        n,
        surface,
        carrier,
    };
    let nb_start = d.usizes()?;
    let nb_j = d.u32s()?;
    let nb_r = d.f32s()?;
    let counters = d.usizes()?;
    if counters.len() != 3 {
        return Err(DecodeError("bad output counters".into()));
    }
    let elapsed_s = d.f64()?;
    let mut snapshots = vec![];
    for _ in 0..d.usize()? {
        snapshots.push((d.f64()?, d.str()?));
    }
    let mut warnings = vec![];
    for _ in 0..d.usize()? {
        warnings.push(d.str()?);
    }
    let mut history = vec![];
    for _ in 0..d.usize()? {
        let mut rows = vec![];
        for _ in 0..d.usize()? {
            rows.push((d.f64()?, d.f64s()?));
        }
        history.push(rows);
    }
    let mut probe_states = vec![];
    for _ in 0..d.usize()? {
        probe_states.push(d.f64s()?);
    }
    if !d.done() {
        return Err(DecodeError("trailing bytes after the checkpoint".into()));
    }
    Ok(Checkpoint {
        case_toml,
        sim: SavedSim {
            time,
            step,
            stats,
            last_solve,
            particles,
            nb_start,
            nb_j,
            nb_r,
        },
        progress: RunProgress {
            n_probe: counters[0],
            n_out: counters[1],
            n_shot: counters[2],
            elapsed_s,
            snapshots,
            warnings,
            history,
            probe_states,
        },
    })
}
