//! Case 4, the solitary wave on the flat plate against the paper's timeline (the measurements of
//! `tests/physics/case4_solitary_plate.rs`): the force probe of the plate
//! (`probes/force_plate.csv`) and the summary's events. Issue 4's targets: first contact within
//! 0.05 s of the paper's t0 = 1.575 s; the raw force before it below 1 % of the Fz peak; Fz
//! falling by at least 30 % of its peak within 0.1 s of the water reaching the top face; the
//! reaction form within 15 % of the pressure integration at the (filtered) Fz peak. The water on
//! the top face against the paper's t1-t2 = 1.75-1.8 s is a regression bound of 0.1 s (early at
//! l0 = 4 mm).

use super::{Check, Level, Plots, Runner, ValidationCase, observe_any};
use crate::case::presets::{PLATE_PAPER_TIMES, solitary_plate, solitary_plate_near};
use crate::case::{Block, Case};
use crate::output::read_csv;
use crate::particles::Kind;
use crate::pipeline::Simulation;
use crate::run::Observer;
use std::any::Any;
use std::path::Path;

/// Case 4 (2D) at `l0` started near the plate (`solitary-plate-2d-near`: the theory's wave
/// placed where the Goring piston's crest is at 1.30 s, the tank 1.8 m long), to 2.0 s (the
/// paper's t3), the snapshot times within it: the quick validation's case and the 4 mm test's
/// (`tests/physics/case4_solitary_plate.rs`). With the piston at 4 mm the wave arrives 8 % low
/// and whether it crosses onto the top face is decided by the last bits (one or two members in
/// six kept it dry at stops 30-31, none of six at stop 32); the theory's wave crosses in every
/// run. The piston's own wave
/// is checked by the piston case (src/validate/solitary_wave.rs).
fn near_case(l0: f64) -> Case {
    let mut c = solitary_plate_near(2, l0);
    c.end_time = 2.0;
    c.output.snapshot_times.retain(|&t| t <= c.end_time);
    c
}

/// Largest |F| (the raw pressure integration, Fz or Fx, N/m) at the samples before the first
/// contact, from the rows of the plate's force probe (columns fx, fz, ...). The raw series: the
/// filtered one at a sample within half its window of the contact already averages the impact.
/// The probe file's times are rounded to 1e-6 s (`output::TIME_RESOLUTION_S`), the event's is
/// not: a sample counts as before the contact only if it is more than that earlier, so the
/// contact's own sample read back from the file (1.576119 against 1.5761194) is not taken for
/// one before it.
pub fn force_before_contact(rows: &[(f64, Vec<f64>)], contact: f64) -> f64 {
    rows.iter()
        .filter(|r| r.0 < contact - crate::output::TIME_RESOLUTION_S)
        .map(|r| r.1[0].abs().max(r.1[1].abs()))
        .fold(0.0, f64::max)
}

/// The largest fall of the filtered Fz within 0.1 s after the water reaches the top face.
pub fn fall_after_top_wet(rows: &[(f64, Vec<f64>)], top_wet: f64) -> f64 {
    let mut drop = 0.0f64;
    let mut high = f64::MIN;
    for v in rows
        .iter()
        .filter(|r| r.0 >= top_wet && r.0 <= top_wet + 0.1)
        .map(|r| r.1[3])
    {
        high = high.max(v);
        drop = drop.max(high - v);
    }
    drop
}

#[derive(Debug, Default)]
struct Watch {
    plate: Option<Block>,
    half: f64,
    fluid: (usize, usize),
    seen: bool,
    inside: usize,
}

impl Watch {
    fn see<const D: usize>(&mut self, sim: &Simulation<D>) {
        let p = &sim.particles;
        let n = p.count(Kind::Fluid);
        if !self.seen {
            self.fluid.0 = n;
            self.seen = true;
        }
        self.fluid.1 = n;
        if let Some(b) = &self.plate {
            self.inside = (0..p.len())
                .filter(|&i| {
                    p.kind[i] == Kind::Fluid
                        && (0..D).all(|k| {
                            p.pos[i][k] > b.min[k] + self.half && p.pos[i][k] < b.max[k] - self.half
                        })
                })
                .count();
        }
    }
}

impl Observer for Watch {
    fn observe(&mut self, sim: &dyn Any) {
        observe_any!(self, sim);
    }
}

/// The validation case: the near variant at l0 = 4 mm to 2.0 s (quick, as the test), or the
/// preset, with its piston, at the paper's l0 = 2 mm (full).
pub struct Plate;

impl ValidationCase for Plate {
    fn name(&self) -> String {
        "solitary-plate-2d".into()
    }

    fn case(&self, level: Level) -> Case {
        match level {
            Level::Quick => near_case(0.004),
            Level::Full => solitary_plate(2, 0.002),
        }
    }

    fn measure(&self, case: &Case, run_dir: &Path, run: &mut Runner<'_>) -> (Vec<Check>, Plots) {
        let name = self.name();
        let mut w = Watch {
            plate: case.solid.iter().find(|b| b.name == "plate").map(|b| {
                let faces: Vec<_> = (0..b.min.len())
                    .map(|k| b.built_faces(k, case.l0))
                    .collect();
                Block {
                    min: faces.iter().map(|f| f.0).collect(),
                    max: faces.iter().map(|f| f.1).collect(),
                }
            }),
            half: 0.5 * case.l0,
            ..Default::default()
        };
        let summary = match run(&mut w) {
            Ok(s) => s,
            Err(e) => return (vec![Check::missing(&name, "run", e)], vec![]),
        };
        let ev = |k: &str| summary.events.get(k).copied();
        let rows = match read_csv(&run_dir.join("probes").join("force_plate.csv")) {
            Ok((_, rows)) => rows,
            Err(e) => return (vec![Check::missing(&name, "force", e.to_string())], vec![]),
        };
        let mut checks = vec![];
        let t0 = PLATE_PAPER_TIMES[0];
        let (Some(contact), Some(fz_max)) = (ev("first_contact_s"), ev("fz_max_N_per_m")) else {
            checks.push(Check::missing(
                &name,
                "first contact",
                "no contact event".into(),
            ));
            return (checks, vec![]);
        };
        checks.push(Check::at_target(
            &name,
            "first contact",
            contact,
            format!("{contact:.3} s ({:+.3} s)", contact - t0),
            format!("paper t0 = {t0} s"),
            "within 0.05 s".into(),
            (contact - t0).abs() < 0.05,
        ));
        let before = force_before_contact(&rows, contact);
        let frac = before / fz_max;
        checks.push(Check::at_target(
            &name,
            "largest force before contact / Fz peak",
            frac,
            format!("{:.2} % ({before:.3} of {fz_max:.2} N/m)", 100.0 * frac),
            "0 (dry plate)".into(),
            "below 1 %".into(),
            frac < 0.01,
        ));
        match ev("top_wet_s") {
            Some(tw) => {
                let (t1, t2) = (PLATE_PAPER_TIMES[1], PLATE_PAPER_TIMES[2]);
                let off = if tw < t1 {
                    tw - t1
                } else if tw > t2 {
                    tw - t2
                } else {
                    0.0
                };
                checks.push(Check::regression(
                    &name,
                    "water on the top face (top_wet)",
                    tw,
                    format!("{tw:.3} s ({off:+.3} s from the window)"),
                    format!("paper t1-t2 = {t1}-{t2} s"),
                    "within 0.1 s of the window".into(),
                    off.abs() <= 0.1,
                    "within the window".into(),
                    off == 0.0,
                ));
                let drop = fall_after_top_wet(&rows, tw);
                checks.push(Check::at_target(
                    &name,
                    "fall of Fz within 0.1 s of top_wet / Fz peak",
                    drop / fz_max,
                    format!("{:.0} %", 100.0 * drop / fz_max),
                    "the paper: Fz falls as water loads the top".into(),
                    "at least 30 %".into(),
                    drop >= 0.3 * fz_max,
                ));
            }
            None => checks.push(Check::missing(
                &name,
                "water on the top face (top_wet)",
                "the water never reached the top face".into(),
            )),
        }
        if let Some(r) = ev("fz_reaction_at_fz_max_N_per_m") {
            checks.push(Check::relative(
                &name,
                "reaction form / pressure integration at the Fz peak",
                r / fz_max,
                1.0,
                "",
                0.15,
                0.15,
            ));
        }
        checks.push(Check::at_target(
            &name,
            "fluid particles inside the plate at the end",
            w.inside as f64,
            w.inside.to_string(),
            "0".into(),
            "none".into(),
            w.inside == 0,
        ));
        checks.push(Check::particles_conserved(&name, w.fluid.0, w.fluid.1));
        (checks, vec![])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_contact_sample_read_back_from_the_file_is_not_before_the_contact() {
        // stop 34's 2 mm run: first contact 1.5761194029850745 s, its sample written 1.576119
        let contact = 1.576_119_402_985_074_5;
        let rows = vec![
            (1.574_3, vec![0.0, 0.0]),
            (1.576_119, vec![0.012_6, 0.217_6]),
            (1.578_4, vec![0.1, 0.96]),
        ];
        assert_eq!(force_before_contact(&rows, contact), 0.0);
        let wet = vec![(1.574_3, vec![0.0, 0.05]), (1.576_119, vec![0.0, 0.2])];
        assert_eq!(force_before_contact(&wet, contact), 0.05);
    }
}
