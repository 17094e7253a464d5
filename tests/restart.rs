//! Checkpoints and restart (issue 7): a run stopped at a checkpoint and restarted produces the
//! same files, to the last bit, as the uninterrupted run; a corrupt newest checkpoint falls back
//! to the one before; a restart refuses a changed case; the last two checkpoints are kept.

mod common;

use common::{compare_runs, copy_dir};
use mps::RunError;
use mps::case::{Case, load_spec};
use mps::checkpoint;
use mps::run::{RunOptions, run_case};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The dam break at a / 10 to 0.3 s (548 particles, 281 steps, 7 snapshots), a checkpoint
/// every 40 steps.
fn case() -> Case {
    load_spec(
        "dam-break",
        &[
            "l0=0.0146".into(),
            "end_time=0.3".into(),
            "output.checkpoint_steps=40".into(),
        ],
    )
    .expect("a valid case")
}

fn folder(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mps-restart-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn opts(dir: &Path, restart: bool) -> RunOptions {
    RunOptions {
        out_dir: dir.to_path_buf(),
        threads: 2,
        restart,
        ..Default::default()
    }
}

#[test]
fn a_restarted_run_is_bit_identical_and_checkpoints_are_safe() {
    let c = case();
    let full = folder("full");
    run_case(&c, &opts(&full, false), &mut |_| {}).expect("the full run completes");

    // stop at step 120 as a signal would: a checkpoint at the end of that step
    let part = folder("part");
    let stop = Arc::new(AtomicUsize::new(0));
    let flag = stop.clone();
    let mut o = opts(&part, false);
    o.stop = Some(stop);
    let r = run_case(&c, &o, &mut |p| {
        if p.steps >= 120 {
            flag.store(15, Ordering::SeqCst);
        }
    });
    match r {
        Err(RunError::Interrupted { step, signal, .. }) => {
            assert_eq!((step, signal), (120, 15));
        }
        other => panic!("expected an interruption, got {other:?}"),
    }
    let ck = checkpoint::list(&part);
    let names: Vec<String> = ck
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into())
        .collect();
    assert_eq!(
        names,
        ["checkpoint_000000120.mpsck", "checkpoint_000000080.mpsck"],
        "the last two are kept"
    );
    let summary = std::fs::read_to_string(part.join("summary.json")).unwrap();
    assert!(summary.contains("\"status\": \"failed: interrupted by signal 15"));
    assert!(summary.contains("checkpoint_000000120.mpsck"));
    let corrupt = folder("corrupt");
    copy_dir(&part, &corrupt);
    let changed = folder("changed");
    copy_dir(&part, &changed);

    run_case(&c, &opts(&part, true), &mut |_| {}).expect("the restart completes");
    compare_runs(&full, &part, &[]);

    // a corrupt newest checkpoint: the one before is used, and the result is the same
    let newest = checkpoint::list(&corrupt)[0].clone();
    let mut bytes = std::fs::read(&newest).unwrap();
    let k = bytes.len() / 2;
    bytes[k] ^= 0x40;
    std::fs::write(&newest, bytes).unwrap();
    let s = run_case(&c, &opts(&corrupt, true), &mut |_| {}).expect("falls back");
    assert!(
        s.warnings.iter().any(|w| w.contains("checksum")),
        "the skipped checkpoint is reported: {:?}",
        s.warnings
    );
    compare_runs(&full, &corrupt, &["warnings"]);

    // a changed case is refused, naming the key
    let mut other = c.clone();
    other.end_time = 0.4;
    match run_case(&other, &opts(&changed, true), &mut |_| {}) {
        Err(RunError::Restart { message, .. }) => {
            assert!(message.contains("`end_time`"), "{message}")
        }
        r => panic!("a changed case must be refused, got {r:?}"),
    }
    // and so is a folder without checkpoints
    let empty = folder("empty");
    copy_dir(&full, &empty);
    std::fs::remove_dir_all(empty.join("checkpoints")).unwrap();
    assert!(matches!(
        run_case(&c, &opts(&empty, true), &mut |_| {}),
        Err(RunError::Restart { .. })
    ));
    for d in [full, part, corrupt, changed, empty] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// With a multigrid hierarchy carried over steps (`cg-sa`, rebuilt at the latest every 7
/// solves; a coarsest level of 50 so that this small case has levels), a checkpoint waits for
/// a step that builds the hierarchy afresh, as the restart does: the restarted run is still
/// the same to the last bit.
#[test]
fn a_restart_with_a_carried_hierarchy_is_bit_identical() {
    let c = load_spec(
        "dam-break",
        &[
            "l0=0.0146".into(),
            "end_time=0.3".into(),
            "output.checkpoint_steps=25".into(),
            "method.solver.sa_coarse_size=50".into(),
            "method.solver.sa_max_reuse=7".into(),
        ],
    )
    .expect("a valid case");
    let full = folder("carried-full");
    run_case(&c, &opts(&full, false), &mut |_| {}).expect("the full run completes");
    let part = folder("carried-part");
    let stop = Arc::new(AtomicUsize::new(0));
    let flag = stop.clone();
    let mut o = opts(&part, false);
    o.stop = Some(stop);
    let r = run_case(&c, &o, &mut |p| {
        if p.steps >= 100 {
            flag.store(15, Ordering::SeqCst);
        }
    });
    match r {
        // seen at step 100 (progress is reported every 20 steps), the checkpoint waits for
        // the next build, at most the 7 solves of a hierarchy (here built at steps 1, 8, ...,
        // 99, 106 unless the iterations grow: not after step 100)
        Err(RunError::Interrupted { step, .. }) => assert!((101..=107).contains(&step), "{step}"),
        other => panic!("expected an interruption, got {other:?}"),
    }
    run_case(&c, &opts(&part, true), &mut |_| {}).expect("the restart completes");
    compare_runs(&full, &part, &[]);
    for d in [full, part] {
        let _ = std::fs::remove_dir_all(d);
    }
}
