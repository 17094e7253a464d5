//! The report machinery of `mps validate` and `mps convergence` on tiny configurations (the
//! real `--quick` run takes minutes and is not part of the test suite).

use mps::case::Case;
use mps::validate::{Level, Plots, Runner, ValidationCase, still_water::StillWater, validate};
use std::path::{Path, PathBuf};

/// The still-water validation case on a 12.5 mm lattice for 2 s (9 layers: at 20 mm the
/// interior fit spans two rows of particles, and a single fit is not a measure).
struct TinyStill;

impl ValidationCase for TinyStill {
    fn name(&self) -> String {
        "tiny-still".into()
    }
    fn case(&self, level: Level) -> Case {
        let mut c = StillWater { dim: 2 }.case(level);
        c.l0 = 0.0125;
        c.end_time = 2.0;
        c.probes.pressure.clear();
        c
    }
    fn measure(
        &self,
        case: &Case,
        dir: &Path,
        run: &mut Runner<'_>,
    ) -> (Vec<mps::validate::Check>, Plots) {
        let (mut checks, plots) = StillWater { dim: 2 }.measure(case, dir, run);
        for c in &mut checks {
            c.case = self.name();
        }
        (checks, plots)
    }
}

/// A case that cannot be run: its check fails.
struct Broken;

impl ValidationCase for Broken {
    fn name(&self) -> String {
        "broken".into()
    }
    fn case(&self, level: Level) -> Case {
        let mut c = TinyStill.case(level);
        c.l0 = -1.0;
        c
    }
    fn measure(
        &self,
        case: &Case,
        dir: &Path,
        run: &mut Runner<'_>,
    ) -> (Vec<mps::validate::Check>, Plots) {
        TinyStill.measure(case, dir, run)
    }
}

fn folder(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mps-report-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn the_report_has_the_table_the_plots_and_the_verdict() {
    let out = folder("validate");
    let cases: Vec<Box<dyn ValidationCase>> = vec![Box::new(TinyStill), Box::new(Broken)];
    let r = validate(&cases, Level::Quick, &out, 2, |_| {}).unwrap();
    let tiny = &r.cases[0];
    assert_eq!(tiny.checks.len(), 6);
    assert!(tiny.checks.iter().all(|c| c.pass), "{:#?}", tiny.checks);
    assert!(!r.cases[1].checks[0].pass, "the broken case fails");
    assert_eq!(r.failed(), 1);
    assert!(!r.passed());
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("| case | check | measured | reference | tolerance (pass criterion) | issue target | result | target met |"));
    assert!(md.contains("| tiny-still | hydrostatic slope"));
    assert!(md.contains("**FAIL**"));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("<table>") && html.contains("class=\"fail\""));
    for p in &tiny.plots {
        assert!(md.contains(&format!("]({p})")) && html.contains(&format!("src=\"{p}\"")));
        let bytes = std::fs::read(out.join(p)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"), "{p} is a PNG");
    }
    assert!(
        tiny.plots
            .iter()
            .any(|p| p.ends_with("tiny-still_pressure.png"))
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(json["cases"].as_array().unwrap().len(), 2);
    assert!(out.join("runs/tiny-still/summary.json").is_file());
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn a_convergence_study_tabulates_figures_with_their_order() {
    let out = folder("convergence");
    let sets = ["end_time=0.1".to_string(), "output.interval=0".to_string()];
    let s = mps::convergence::convergence(
        "still-water",
        &sets,
        &[0.016, 0.024, 0.02],
        1,
        &out,
        2,
        |_| {},
    )
    .unwrap();
    assert_eq!(s.l0, vec![0.024, 0.02, 0.016], "coarse to fine");
    assert!(s.status.iter().all(|st| st == "completed"));
    let speed = s
        .figures
        .iter()
        .find(|f| f.name == "max_speed_end_m_per_s")
        .unwrap();
    assert_eq!(speed.values.len(), 3);
    assert!(s.figures.iter().any(|f| f.name.ends_with(".p_Pa_at_end")));
    let md = std::fs::read_to_string(out.join("convergence.md")).unwrap();
    assert!(md.contains(
        "| figure | l0 = 0.024 m | l0 = 0.02 m | l0 = 0.016 m | observed order | Richardson limit |"
    ));
    assert!(out.join("convergence.csv").is_file());
    assert!(out.join("plots/max_speed_end_m_per_s.png").is_file());
    let _ = std::fs::remove_dir_all(out);
}

/// Several members a spacing: each run in its own folder, every figure's median within its
/// range, and the perturbation of 1e-6 l0 enough to change the still tank's largest speed.
#[test]
fn an_ensemble_gives_each_figure_its_median_and_range() {
    let out = folder("ensemble");
    let sets = ["end_time=0.1".to_string(), "output.interval=0".to_string()];
    let s = mps::convergence::convergence("still-water", &sets, &[0.024, 0.02], 3, &out, 2, |_| {})
        .unwrap();
    assert_eq!(s.members, 3);
    for m in 0..3 {
        assert!(
            out.join(format!("l0_0.024/member_{m}/summary.json"))
                .is_file()
        );
    }
    for f in &s.figures {
        for k in 0..2 {
            if f.values[k].is_finite() {
                assert!(
                    f.min[k] <= f.values[k] && f.values[k] <= f.max[k],
                    "{}",
                    f.name
                );
            }
        }
    }
    let speed = s
        .figures
        .iter()
        .find(|f| f.name == "max_speed_end_m_per_s")
        .unwrap();
    assert_eq!(speed.count, vec![3, 3], "every member has it");
    assert!(speed.max[0] > speed.min[0], "the members differ: {speed:?}");
    let md = std::fs::read_to_string(out.join("convergence.md")).unwrap();
    assert!(md.contains("3 runs a spacing"));
    let _ = std::fs::remove_dir_all(out);
}
