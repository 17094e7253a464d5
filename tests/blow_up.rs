//! The blow-up guard (issue 7) on cases made to blow up: the run stops with a diagnosis (step,
//! time, the particles at fault, the largest speed, the last pressure solve), keeps its
//! snapshots and checkpoints, marks `summary.json` failed and exits non-zero.

use std::path::{Path, PathBuf};
use std::process::Command;

const MPS: &str = env!("CARGO_BIN_EXE_mps");

fn folder(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mps-blowup-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn run(dir: &Path, sets: &[&str]) -> (Option<i32>, String, serde_json::Value) {
    let mut cmd = Command::new(MPS);
    cmd.args(["run", "dam-break", "--threads", "2", "--out"])
        .arg(dir);
    for s in sets {
        cmd.args(["--set", s]);
    }
    let out = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!err.contains("panicked"), "{err}");
    let summary = std::fs::read_to_string(dir.join("summary.json")).expect("a summary");
    (
        out.status.code(),
        err,
        serde_json::from_str(&summary).unwrap(),
    )
}

#[test]
fn a_violent_case_stops_with_a_diagnosis_and_keeps_its_last_good_files() {
    // gravity 500 times too strong, and the walls free to pull on the water leaving them
    // (with their suction bounded, the default since stop 32, the run survives): the water is
    // thrown through the tank within ~200 steps
    let dir = folder("gravity");
    let (code, err, s) = run(
        &dir,
        &[
            "l0=0.0146",
            "end_time=0.5",
            "fluid.gravity=5000",
            "method.courant=1.0",
            "method.bound_wall_suction=false",
            "output.interval=0.002",
            "output.checkpoint_steps=10",
        ],
    );
    assert_eq!(code, Some(1), "non-zero exit: {err}");
    let status = s["status"].as_str().unwrap();
    assert!(status.starts_with("failed: step "), "{status}");
    let f = &s["failure"];
    let reason = f["reason"].as_str().unwrap();
    assert!(
        ["non-finite", "speed", "left the domain", "inside a solid"].contains(&reason),
        "{reason}"
    );
    let step = f["step"].as_u64().unwrap();
    assert!(step > 0 && f["time_s"].as_f64().unwrap() > 0.0);
    assert!(
        !f["particles"].as_array().unwrap().is_empty(),
        "particles named"
    );
    assert!(f["solver_iterations"].as_u64().unwrap() > 0);
    assert!(err.contains("largest fluid speed") && err.contains("last pressure solve"));
    // the diagnosis state, and the last good snapshots and checkpoints, all complete
    assert!(dir.join("failure.vtu").is_file());
    let pvd = std::fs::read_to_string(dir.join("particles.pvd")).unwrap();
    let snaps: Vec<&str> = pvd
        .split("file=\"")
        .skip(1)
        .map(|p| p.split('"').next().unwrap())
        .collect();
    assert!(snaps.len() > 2);
    assert!(snaps.iter().all(|f| dir.join(f).is_file()));
    let ck = mps::checkpoint::list(&dir);
    assert_eq!(ck.len(), 2, "the last two checkpoints are kept");
    let newest = ck[0].display().to_string();
    assert_eq!(s["checkpoint"].as_str(), Some(newest.as_str()));
    // the restart from the last good checkpoint reaches the same diagnosis
    let r = Command::new(MPS)
        .args(["run", "--threads", "2", "--restart"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(r.status.code(), Some(1));
    let again: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        again["failure"], s["failure"],
        "the same failure after a restart"
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_pressure_solve_that_does_not_converge_stops_the_run() {
    let dir = folder("solver");
    let (code, err, s) = run(
        &dir,
        &[
            "l0=0.0146",
            "end_time=0.1",
            "method.solver.max_iterations=3",
            // Jacobi CG: the multigrid of a system this small is one exact coarse solve,
            // which converges in one iteration
            "method.solver.kind=cg-jacobi",
        ],
    );
    assert_eq!(code, Some(1), "{err}");
    let f = &s["failure"];
    assert_eq!(f["reason"], "pressure solve");
    assert_eq!(f["step"], 0);
    assert_eq!(f["solver_iterations"], 3);
    assert!(f["solver_residual"].as_f64().unwrap() > 1e-8);
    assert!(err.contains("did not converge"), "{err}");
    let _ = std::fs::remove_dir_all(dir);
}
