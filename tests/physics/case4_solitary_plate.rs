//! Case 4: the solitary wave of case 3 on the fixed flat plate, 2D, l0 = 4 mm (paper: 2 mm),
//! forces on the plate against the paper's stages (its Fig. 4-6).
//!
//! The tank is shortened from 2.5 m to 2.0 m and the run stops at 2.0 s (the paper's t3): the
//! wave's front (eta > 1 % of H) reaches 2.0 m at about 1.9 s, and what the end wall reflects
//! travels back 0.6 m to the plate's trailing edge (1.404 m) at the wave speed, 1.2 m/s: after
//! 2.4 s, after this test ends. t4 (2.35 s) is not checked.
//!
//! Checked, issue 4's targets: the raw force below 1 % of the Fz peak before the first contact;
//! the first contact within 0.05 s of the paper's t0; Fz rising after it to a positive peak;
//! the water reaching the top face, and Fz falling by at least 30 % of its peak within 0.1 s of it;
//! the reaction form within 15 % of the pressure integration at the (filtered) peak; particles
//! conserved, none inside the plate.
//!
//! Measured (this test, stop 15, 2026-12-14, shifting capped at A = 0.3): first contact 1.570 s
//! (0.005 s before t0), |F| before it 0.030 N/m (0.1 % of the peak), Fz max 27.84 N/m at 1.678 s,
//! the reaction form 0.967 of it there; the water crosses onto the top at 1.674 s (0.076 s before
//! the paper's t1) and Fz falls by 97 % of its peak within 0.1 s. (`mps validate --quick` runs the
//! same case with other output times, so other step sizes: contact 1.570 s, top_wet 1.708 s, Fz max
//! 20.22 N/m, forms 0.975, fall 84 %.) With the cap at A = 0.1 (stop 14) the wave arrived 7.6 % low
//! and its run-up reached the top's level without crossing, so the fall after top_wet could not be
//! measured at 4 mm. History: with the wall particles' own pressure the forms differed by 8-23 % at
//! the peak and the approaching water pushed the plate (up to 6 % of the peak) before it touched,
//! from the leading corner's impulse (water 1.46 l0 below the corner seemed 0.96 l0 away along its
//! diagonal normal). The filtered peak at 4 mm is a 0.02 s impact spike that moves by a third
//! between runs that differ in the last bits (17-29 N/m), and so does the crossing onto the
//! top: six runs differing only in the pressure solver's last digits (stop 17, BENCHMARKS.md)
//! put `top_wet_s` at 1.674-1.772 s or nowhere, and the fall after it passes in four.

use crate::common::{fluid_count, simulation};
use mps::case::Case;
use mps::case::presets::PLATE_PAPER_TIMES;
use mps::particles::Kind;
use mps::pipeline::Simulation;
use mps::probes::{Probe, ProbeContext};
use mps::run::case_probes;
use mps::step::timestep::land_on;
use mps::validate::plate::{fall_after_top_wet, force_before_contact, short_case};

const L0: f64 = 0.004;
/// Largest |F| before first contact (the raw pressure integration), as a fraction of the Fz
/// peak: the target.
const BEFORE_CONTACT: f64 = 0.01;
/// The two force forms at the Fz peak: the target.
const REACTION_AGREEMENT: f64 = 0.15;

/// A probe's rows: (time, values).
type Rows = Vec<(f64, Vec<f64>)>;

/// Run with the case's probes as a run does; returns the plate's completed rows and events.
fn run_plate(case: &Case, sim: &mut Simulation<2>) -> (Rows, Vec<(String, f64)>) {
    let mut probes: Vec<Box<dyn Probe<2>>> = case_probes::<2>(case);
    let k = probes
        .iter()
        .position(|p| p.name() == "force_plate")
        .expect("a force probe on the plate");
    let every = case.output.probe_interval;
    let mut rows = vec![];
    let mut n = 0usize;
    loop {
        if sim.time + 1e-9 >= n as f64 * every {
            let ctx = ProbeContext {
                particles: &sim.particles,
                l0: sim.l0,
                time: sim.time,
                sim: Some(sim),
            };
            rows.push((sim.time, probes[k].sample(&ctx)));
            n += 1;
        }
        if sim.time >= case.end_time - 1e-9 {
            break;
        }
        let target = n as f64 * every;
        let dt = land_on(sim.time, sim.courant_dt(), target);
        sim.advance(dt).expect("the step succeeds");
        if (sim.time - target).abs() < 1e-9 {
            sim.time = target;
        }
    }
    probes[k].finish(&mut rows);
    let events = probes[k].events(&rows);
    (rows, events)
}

fn event(events: &[(String, f64)], name: &str) -> f64 {
    events
        .iter()
        .find(|e| e.0 == name)
        .unwrap_or_else(|| panic!("event {name} missing: {events:?}"))
        .1
}

#[test]
fn solitary_wave_on_the_plate_forces_and_stages() {
    crate::common::on_one_thread(|| {
        let case = short_case(L0);
        let mut sim = simulation::<2>(&case);
        let fluid0 = fluid_count(&sim);
        let (rows, events) = run_plate(&case, &mut sim);
        assert_eq!(fluid_count(&sim), fluid0, "particle count constant");
        eprintln!("events: {events:#?}");

        let t0 = PLATE_PAPER_TIMES[0];
        let contact = event(&events, "first_contact_s");
        let top_wet = events.iter().find(|e| e.0 == "top_wet_s").map(|e| e.1);
        let fz_max = event(&events, "fz_max_N_per_m");
        let fz_max_t = event(&events, "fz_max_time_s");
        let fz_reaction = event(&events, "fz_reaction_at_fz_max_N_per_m");
        // the measurements of `mps validate` (src/validate/plate.rs)
        let before = force_before_contact(&rows, contact);
        let tw = top_wet.expect("the water reaches the plate's top face (a top_wet_s event)");
        let drop = fall_after_top_wet(&rows, tw);
        let ratio = fz_reaction / fz_max;
        eprintln!(
            "first contact {contact:.3} s (paper t0 {t0}), top wet {tw} s, \
         Fz max {fz_max:.2} N/m at {fz_max_t:.3} s (reaction form {fz_reaction:.2}, ratio \
         {ratio:.3}), |F| before contact {before:.3} N/m, fall after top wet {drop} N/m"
        );
        assert!(
            before < BEFORE_CONTACT * fz_max,
            "force before first contact {before} below {BEFORE_CONTACT} of the peak {fz_max}"
        );
        assert!(
            (contact - t0).abs() < 0.05,
            "first contact {contact} within 0.05 s of t0 = {t0}"
        );
        assert!(
            fz_max > 0.0 && fz_max_t > contact,
            "Fz rises after contact to a positive maximum"
        );
        assert!(
            drop >= 0.3 * fz_max,
            "after top_wet ({tw} s) Fz falls by {drop}, at least 30 % of its maximum {fz_max}, \
             within 0.1 s"
        );
        assert!(
            (ratio - 1.0).abs() < REACTION_AGREEMENT,
            "reaction form {fz_reaction} / pressure integration {fz_max} at the peak = {ratio}, \
         within {REACTION_AGREEMENT}"
        );
        // no fluid particle inside the plate
        let p = &sim.particles;
        let b = &case.solid[1];
        let inside = (0..p.len()).filter(|&i| {
            p.kind[i] == Kind::Fluid
                && (0..2)
                    .all(|k| p.pos[i][k] > b.min[k] + 0.5 * L0 && p.pos[i][k] < b.max[k] - 0.5 * L0)
        });
        assert_eq!(inside.count(), 0, "fluid inside the plate");
    })
}
