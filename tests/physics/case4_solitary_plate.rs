//! Case 4: the solitary wave of case 3 on the fixed flat plate, 2D, l0 = 4 mm (paper: 2 mm),
//! forces on the plate against the paper's stages (its Fig. 4-6).
//!
//! The run is the near variant (`solitary-plate-2d-near` at 4 mm, stop 19): the case-4 plate
//! and tank width, the wave placed as the third-order solitary wave where the Goring piston's
//! crest is at 1.30 s, the clock starting there, the tank 1.8 m long, to 2.0 s (the paper's
//! t3; the end wall's reflection reaches the plate's trailing edge after 2.2 s). t4 (2.35 s) is
//! not checked. The piston itself is checked by case 3's tests.
//!
//! Checked, issue 4's targets: the raw force below 1 % of the Fz peak before the first contact;
//! the first contact within 0.05 s of the paper's t0; Fz rising after it to a positive peak;
//! the water reaching the top face, and Fz falling by at least 30 % of its peak within 0.1 s of it;
//! the reaction form within 15 % of the pressure integration at the (filtered) peak; particles
//! conserved, none inside the plate.
//!
//! Measured (this test, stop 34, 2026-12-18, the steps landing evenly on the output times):
//! first contact 1.563 s, |F| before it 0.033 N/m, Fz max 30.09 N/m at 1.641 s, the reaction
//! form 0.983 of it; the water on the top from 1.708 s, Fz falls by 80 % of its peak within
//! 0.1 s.
//! Measured (this test, stop 33, 2026-12-18, the surface particles' pressure at the water's
//! surface, `method.surface_head`): first contact 1.566 s, |F| before it 0.051 N/m, Fz max
//! 36.05 N/m at 1.680 s, the reaction form 0.987 of it; the water on the top from 1.677 s, Fz
//! falls by 101 % of its peak within 0.1 s.
//! Measured (this test, stop 32, 2026-12-18, the default's rest-shift floor tied to the
//! Courant number and the wall fixes): first contact 1.563 s, no force before it, Fz max
//! 24.14 N/m at 1.680 s, the reaction form 0.998 of it; the water on the top from 1.683 s, Fz
//! falls by 91 % of its peak within 0.1 s.
//! Measured (this test, stop 27, 2026-12-17, the plate placed exactly at its 25.4 mm clearance
//! above the water as built): first contact 1.563 s (0.012 s before t0), no force before it, Fz
//! max 36.73 N/m at 1.680 s, the reaction form 0.990 of it; the water on the top from 1.704 s,
//! Fz falls by 64 % of its peak within 0.1 s. (Stop 19, the plate on the water's lattice with a
//! 24 mm clearance: contact 1.551 s, Fz max 61.09 N/m, top wet 1.668 s, fall 77 %.) Why the
//! near variant: with the piston at 4 mm the wave arrives 8 % low, and
//! whether its run-up crosses onto the top was decided by the last bits (stop 17: six runs
//! differing only in the solver's last digits put `top_wet_s` at 1.674-1.772 s or nowhere, and
//! the fall passed in four). With the theory's wave the crossing is robust: four such runs
//! (`sa_max_reuse` 1 and 10, tolerance 1e-8/1e-9/1e-10) give contact 1.551 s, `top_wet_s`
//! 1.668-1.671 s, a fall of 76-91 % and the forms 0.951-1.007 at the peak, while the spike's
//! height moves (51-62 N/m).

use crate::common::{fluid_count, simulation};
use mps::case::Case;
use mps::case::presets::{PLATE_PAPER_TIMES, solitary_plate_near};
use mps::particles::Kind;
use mps::pipeline::Simulation;
use mps::probes::Probe;
use mps::run::{ProbeRows, case_probes, record_probes};
use mps::validate::plate::{fall_after_top_wet, force_before_contact};

const L0: f64 = 0.004;
/// The paper's t3; the end wall's reflection reaches the plate's trailing edge after 2.2 s.
const END: f64 = 2.0;
/// Largest |F| before first contact (the raw pressure integration), as a fraction of the Fz
/// peak: the target.
const BEFORE_CONTACT: f64 = 0.01;
/// The two force forms at the Fz peak: the target.
const REACTION_AGREEMENT: f64 = 0.15;

/// Run with the case's probes as a run does; returns the plate's completed rows and events.
fn run_plate(case: &Case, sim: &mut Simulation<2>) -> (ProbeRows, Vec<(String, f64)>) {
    let mut probes: Vec<Box<dyn Probe<2>>> = case_probes::<2>(case);
    let k = probes
        .iter()
        .position(|p| p.name() == "force_plate")
        .expect("a force probe on the plate");
    let mut rows = record_probes(case, sim, &mut probes).expect("the run succeeds");
    let events = probes[k].events(&rows[k]);
    (rows.swap_remove(k), events)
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
        let mut case = solitary_plate_near(2, L0);
        case.end_time = END;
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
        let b = case
            .solid
            .iter()
            .find(|s| s.name == "plate")
            .expect("the plate");
        let faces = [0, 1].map(|k| b.built_faces(k, L0));
        let inside = (0..p.len()).filter(|&i| {
            p.kind[i] == Kind::Fluid
                && (0..2).all(|k| {
                    p.pos[i][k] > faces[k].0 + 0.5 * L0 && p.pos[i][k] < faces[k].1 - 0.5 * L0
                })
        });
        assert_eq!(inside.count(), 0, "fluid inside the plate");
    })
}
