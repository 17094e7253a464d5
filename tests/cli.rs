//! The `mps` command line: bad input is refused with a message naming the file and key and
//! leaves no run folder; presets are listed and shown; a shown preset runs into a complete
//! run folder; an existing folder needs --force; garbage never panics.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const MPS: &str = env!("CARGO_BIN_EXE_mps");

/// Exit code of a Rust panic.
const PANIC_EXIT: i32 = 101;

mod scratch;
use scratch::Scratch;

/// A scratch folder of this file's tests.
fn scratch_dir(name: &str) -> Scratch {
    Scratch::new("cli-test", name)
}

fn mps(args: &[&str], cwd: &Path) -> Output {
    Command::new(MPS)
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run the mps binary")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// The still-water preset as a complete case file.
fn shown_still_water(cwd: &Path) -> String {
    let o = mps(&["show", "still-water"], cwd);
    assert!(
        o.status.success(),
        "mps show still-water failed: {}",
        text(&o.stderr)
    );
    text(&o.stdout)
}

/// Replace exactly one occurrence of `from` (so that an edit cannot silently miss).
fn edit(case: &str, from: &str, to: &str) -> String {
    assert_eq!(
        case.matches(from).count(),
        1,
        "`{from}` should occur once in the shown case:\n{case}"
    );
    case.replacen(from, to, 1)
}

/// Assert a refused run: exit code neither 0 nor a panic, stderr contains every `needles`
/// entry, and the --out folder was not created. Returns stderr.
fn assert_refused(o: &Output, out: &Path, needles: &[&str]) -> String {
    let err = text(&o.stderr);
    let code = o.status.code();
    assert!(
        !o.status.success(),
        "expected failure, got success; stderr:\n{err}"
    );
    assert_ne!(code, Some(PANIC_EXIT), "mps panicked:\n{err}");
    assert!(!err.contains("panicked"), "mps panicked:\n{err}");
    for n in needles {
        assert!(err.contains(n), "stderr should mention `{n}`:\n{err}");
    }
    assert!(
        !out.exists(),
        "the run folder {} must not be created for a refused case",
        out.display()
    );
    err
}

fn run_file(
    s: &Scratch,
    file_name: &str,
    contents: &str,
    extra: &[&str],
) -> (Output, PathBuf, PathBuf) {
    let file = s.path(file_name);
    std::fs::write(&file, contents).unwrap();
    let out = s.path("out");
    let mut args = vec![
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--threads",
        "1",
    ];
    args.extend_from_slice(extra);
    (mps(&args, &s.0), file, out)
}

// (a) misspelled keys

#[test]
fn misspelled_top_level_key_is_refused() {
    let s = scratch_dir("typo-top");
    let case = edit(&shown_still_water(&s.0), "l0 = 0.005\n", "l00 = 0.005\n");
    let (o, file, out) = run_file(&s, "typo.toml", &case, &[]);
    assert_refused(&o, &out, &[file.to_str().unwrap(), "l00"]);
}

#[test]
fn misspelled_nested_key_is_refused() {
    let s = scratch_dir("typo-tank");
    let case = edit(&shown_still_water(&s.0), "length = 0.5\n", "lenght = 0.5\n");
    let (o, file, out) = run_file(&s, "typo.toml", &case, &[]);
    // the key is named with its table
    assert_refused(&o, &out, &[file.to_str().unwrap(), "tank.lenght"]);
}

// (b) missing key

#[test]
fn missing_end_time_is_refused() {
    let s = scratch_dir("missing");
    let case = edit(&shown_still_water(&s.0), "end_time = 10.0\n", "");
    let (o, file, out) = run_file(&s, "missing.toml", &case, &[]);
    assert_refused(&o, &out, &[file.to_str().unwrap(), "end_time"]);
}

// (c) negative size

#[test]
fn negative_tank_length_is_refused() {
    let s = scratch_dir("negative");
    let out = s.path("out");
    let o = mps(
        &[
            "run",
            "still-water",
            "--set",
            "tank.length=-1",
            "--out",
            out.to_str().unwrap(),
        ],
        &s.0,
    );
    assert_refused(&o, &out, &["tank.length", "still-water"]);
}

#[test]
fn a_hierarchy_reuse_of_zero_a_growth_below_one_or_a_negative_build_cost_is_refused() {
    for (set, key) in [
        ("method.solver.sa_max_reuse=0", "method.solver.sa_max_reuse"),
        (
            "method.solver.sa_build_cost=-1",
            "method.solver.sa_build_cost",
        ),
        (
            "method.solver.sa_rebuild_growth=0.5",
            "method.solver.sa_rebuild_growth",
        ),
        (
            "method.solver.amg_max_reuse=0",
            "method.solver.amg_max_reuse",
        ),
    ] {
        let s = scratch_dir("reuse");
        let out = s.path("out");
        let o = mps(
            &[
                "run",
                "still-water",
                "--set",
                set,
                "--out",
                out.to_str().unwrap(),
            ],
            &s.0,
        );
        assert_refused(&o, &out, &[key, "still-water"]);
    }
}

// (d) water outside the tank

#[test]
fn water_outside_tank_is_refused() {
    let s = scratch_dir("outside");
    let out = s.path("out");
    let o = mps(
        &[
            "run",
            "still-water",
            "--set",
            "water.0.max=[0.6, 0.114]",
            "--out",
            out.to_str().unwrap(),
        ],
        &s.0,
    );
    let err = assert_refused(&o, &out, &["water.0"]);
    assert!(
        err.contains("outside"),
        "stderr should say the block is outside the tank:\n{err}"
    );
}

#[test]
fn water_outside_tank_in_a_file_is_refused() {
    let s = scratch_dir("outside-file");
    let case = edit(
        &shown_still_water(&s.0),
        "max = [0.5, 0.114]",
        "max = [0.5, 0.3]",
    );
    let (o, file, out) = run_file(&s, "outside.toml", &case, &[]);
    assert_refused(&o, &out, &[file.to_str().unwrap(), "water.0"]);
}

// (e) too coarse for a block

#[test]
fn too_coarse_l0_is_refused() {
    let s = scratch_dir("coarse");
    let out = s.path("out");
    // depth 0.114 m / 0.05 m = 2.3 particles across the water block
    let o = mps(
        &[
            "run",
            "still-water",
            "--set",
            "l0=0.05",
            "--out",
            out.to_str().unwrap(),
        ],
        &s.0,
    );
    let err = assert_refused(&o, &out, &["water.0", "l0"]);
    assert!(
        err.contains("at least 4"),
        "stderr should say at least 4 particles are needed:\n{err}"
    );
}

// (f) presets

#[test]
fn presets_are_listed() {
    let s = scratch_dir("presets");
    let o = mps(&["presets"], &s.0);
    assert!(o.status.success());
    let out = text(&o.stdout);
    let names: Vec<&str> = out
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    for want in ["still-water", "dam-break", "dam-break-lobovsky"] {
        assert!(
            names.contains(&want),
            "`mps presets` should list {want}:\n{out}"
        );
    }
    // every listed preset can be shown
    for name in names {
        let o = mps(&["show", name], &s.0);
        assert!(o.status.success(), "mps show {name}: {}", text(&o.stderr));
        assert!(text(&o.stdout).contains(&format!("name = \"{name}\"")));
    }
}

#[test]
fn unknown_preset_is_refused() {
    let s = scratch_dir("unknown");
    let out = s.path("out");
    let o = mps(
        &["run", "no-such-preset", "--out", out.to_str().unwrap()],
        &s.0,
    );
    assert_refused(&o, &out, &["no-such-preset", "mps presets"]);
}

// (g) a shown preset runs into a complete run folder; (h) --force

fn assert_complete_run_folder(out: &Path) {
    for f in ["case.toml", "summary.json", "particles.pvd"] {
        assert!(out.join(f).is_file(), "run folder lacks {f}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
            .expect("summary.json is JSON");
    assert_eq!(summary["status"], "completed", "summary: {summary}");
    assert!(summary["steps"].as_u64().unwrap() > 0);
    assert!(summary["simulated_time_s"].as_f64().unwrap() >= 0.01 - 1e-9);
    let csvs: Vec<PathBuf> = std::fs::read_dir(out.join("probes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "csv"))
        .collect();
    assert!(!csvs.is_empty(), "no probes/*.csv");
    for c in &csvs {
        let t = std::fs::read_to_string(c).unwrap();
        // comment lines (`# ...`) may precede the header
        let header = t.lines().find(|l| !l.starts_with('#')).unwrap_or("");
        assert!(
            header.starts_with("time_s"),
            "{}: header `{header}`",
            c.display()
        );
        assert!(t.lines().count() >= 2, "{}: no samples", c.display());
    }
    let vtus = std::fs::read_dir(out.join("particles"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|e| e == "vtu")
        })
        .count();
    assert!(vtus >= 1, "no particles/*.vtu");
    // the written case.toml is itself a valid case file (round trip)
    let o = mps(&["show", out.join("case.toml").to_str().unwrap()], out);
    assert!(
        o.status.success(),
        "case.toml of the run does not load: {}",
        text(&o.stderr)
    );
}

#[test]
fn shown_preset_runs_and_rerun_needs_force() {
    let s = scratch_dir("run");
    let file = s.path("still.toml");
    std::fs::write(&file, shown_still_water(&s.0)).unwrap();
    let out = s.path("out");
    let args = [
        "run",
        file.to_str().unwrap(),
        "--set",
        "end_time=0.01",
        "--set",
        "l0=0.01",
        "--out",
        out.to_str().unwrap(),
        "--threads",
        "1",
    ];
    let o = mps(&args, &s.0);
    assert!(o.status.success(), "run failed:\n{}", text(&o.stderr));
    assert_complete_run_folder(&out);
    // the overrides reached the case that ran
    let ran = std::fs::read_to_string(out.join("case.toml")).unwrap();
    assert!(
        ran.contains("l0 = 0.01\n") && ran.contains("end_time = 0.01\n"),
        "case.toml:\n{ran}"
    );

    // (h) again into the same, now non-empty folder: refused, pointing at --force, untouched
    let before = std::fs::read(out.join("summary.json")).unwrap();
    let o = mps(&args, &s.0);
    let err = text(&o.stderr);
    assert!(
        !o.status.success(),
        "a second run into a non-empty folder must fail"
    );
    assert_ne!(o.status.code(), Some(PANIC_EXIT), "{err}");
    assert!(
        err.contains("--force"),
        "stderr should mention --force:\n{err}"
    );
    assert_eq!(
        std::fs::read(out.join("summary.json")).unwrap(),
        before,
        "a refused run must not touch the folder"
    );

    let mut forced = args.to_vec();
    forced.push("--force");
    let o = mps(&forced, &s.0);
    assert!(
        o.status.success(),
        "--force run failed:\n{}",
        text(&o.stderr)
    );
    assert_complete_run_folder(&out);
}

// (i) garbage never panics

/// Deterministic pseudo-random bytes (xorshift64).
fn bytes(seed: u64, n: usize, printable: bool) -> Vec<u8> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    (0..n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let b = (s >> 32) as u8;
            if printable { b' ' + b % 95 } else { b }
        })
        .collect()
}

fn assert_clean_failure(o: &Output, what: &str) {
    let err = text(&o.stderr);
    assert_ne!(
        o.status.code(),
        Some(PANIC_EXIT),
        "{what}: mps panicked:\n{err}"
    );
    assert!(!err.contains("panicked"), "{what}: mps panicked:\n{err}");
    assert!(
        o.status.code().is_some(),
        "{what}: killed by a signal:\n{err}"
    );
    assert!(!o.status.success(), "{what}: garbage accepted");
    assert!(err.contains("error"), "{what}: no error message on stderr");
}

#[test]
fn garbage_case_files_never_panic() {
    let s = scratch_dir("garbage");
    let out = s.path("out");
    let mut inputs: Vec<(String, Vec<u8>)> = vec![
        ("empty".into(), vec![]),
        ("not toml".into(), b"this is not [toml\n = = ]]\n".to_vec()),
        (
            "wrong type".into(),
            b"name = 1\ndim = \"two\"\nl0 = [1]\n".to_vec(),
        ),
        ("only a table".into(), b"[tank]\nlength = 1.0\n".to_vec()),
        ("nul bytes".into(), vec![0u8; 64]),
    ];
    for seed in 0..8 {
        inputs.push((format!("random bytes {seed}"), bytes(seed, 300, false)));
        inputs.push((format!("random text {seed}"), bytes(seed + 100, 300, true)));
    }
    for (what, data) in &inputs {
        let file = s.path("garbage.toml");
        std::fs::write(&file, data).unwrap();
        let o = mps(
            &[
                "run",
                file.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
            &s.0,
        );
        assert_clean_failure(&o, what);
        assert!(!out.exists(), "{what}: run folder created");
    }
}

/// Every prefix of a valid case file (cut at 97 points) loads cleanly or fails with a message;
/// `show` exercises the same loading and validation as `run` without starting a simulation.
#[test]
fn truncated_case_files_never_panic() {
    let s = scratch_dir("truncated");
    let full = shown_still_water(&s.0);
    let file = s.path("cut.toml");
    let step = (full.len() / 97).max(1);
    for cut in (0..full.len()).step_by(step) {
        let mut cut = cut;
        while !full.is_char_boundary(cut) {
            cut += 1;
        }
        std::fs::write(&file, &full[..cut]).unwrap();
        let o = mps(&["show", file.to_str().unwrap()], &s.0);
        let err = text(&o.stderr);
        assert_ne!(
            o.status.code(),
            Some(PANIC_EXIT),
            "cut at {cut}: panicked:\n{err}"
        );
        assert!(
            o.status.code().is_some(),
            "cut at {cut}: killed by a signal"
        );
        if !o.status.success() {
            assert!(
                err.contains("error"),
                "cut at {cut}: failure without a message"
            );
        }
    }
}

// waves (issue 3): unphysical wave heights, gauges outside the tank, bad motion tables

fn refused_set(name: &str, preset: &str, sets: &[&str], needles: &[&str]) -> String {
    let s = scratch_dir(name);
    let out = s.path("out");
    let mut args = vec!["run", preset];
    for a in sets {
        args.push("--set");
        args.push(a);
    }
    args.extend_from_slice(&["--out", out.to_str().unwrap()]);
    let o = mps(&args, &s.0);
    assert_refused(&o, &out, needles)
}

#[test]
fn unphysical_wave_heights_are_refused() {
    for h in ["0", "-0.01", "0.08"] {
        let err = refused_set(
            "wave-height",
            "solitary-wave",
            &[&format!("solid.0.motion.height={h}")],
            &["solid.0.motion.height", "H/d"],
        );
        assert!(err.contains("0.6"), "the bound is named:\n{err}");
    }
}

#[test]
fn gauge_outside_the_tank_is_refused() {
    let err = refused_set(
        "gauge-outside",
        "solitary-wave",
        &["probes.gauge.1.x=3.0"],
        &["probes.gauge.1.x", "outside"],
    );
    assert!(err.contains("solitary-wave"), "{err}");
}

#[test]
fn motion_table_with_time_going_back_is_refused() {
    let s = scratch_dir("motion-table");
    let table = s.path("paddle.csv");
    std::fs::write(
        &table,
        "time_s,x_m\n0.0,0.0\n0.5,0.01\n0.4,0.02\n1.0,0.03\n",
    )
    .unwrap();
    let o = mps(&["show", "solitary-wave"], &s.0);
    let shown = text(&o.stdout);
    let case = edit(
        &shown,
        "law = \"goring\"\nheight = 0.0343\ndepth = 0.0\nstart = 0.0\ntheory = \"first\"",
        "law = \"table\"\nfile = \"paddle.csv\"",
    );
    let (o, file, out) = run_file(&s, "table.toml", &case, &[]);
    let err = assert_refused(
        &o,
        &out,
        &[file.to_str().unwrap(), "solid.0.motion", "paddle.csv"],
    );
    assert!(err.contains("increase"), "says time must increase:\n{err}");
    // the same table with increasing time is accepted up to the run (checked by `show` of the
    // resolved case: the relative path is anchored to the case file's folder)
    std::fs::write(&table, "time_s,x_m\n0.0,0.0\n0.5,0.01\n1.0,0.03\n").unwrap();
    let (o, _, out) = run_file(
        &s,
        "table.toml",
        &case,
        &["--set", "end_time=0.002", "--set", "l0=0.01"],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let resolved = std::fs::read_to_string(out.join("case.toml")).unwrap();
    assert!(resolved.contains(table.to_str().unwrap()), "{resolved}");
}

// the plate of case 4 (issue 4): bad placements are refused; a coarse run writes the force
// probe, its events and the plots

#[test]
fn plate_intersecting_the_tank_walls_is_refused() {
    let err = refused_set(
        "plate-walls",
        "solitary-plate-2d",
        &["solid.1.max=[2.6, 0.152]"],
        &["solitary-plate-2d", "solid.1", "intersects the tank walls"],
    );
    assert!(err.contains("coordinate 0"), "{err}");
}

#[test]
fn plate_intersecting_the_still_water_is_refused() {
    let err = refused_set(
        "plate-water",
        "solitary-plate-2d",
        &["solid.1.min=[1.1, 0.1]"],
        &[
            "solitary-plate-2d",
            "solid.1",
            "overlaps the still water",
            "water.0",
        ],
    );
    assert!(err.contains("plate"), "{err}");
}

#[test]
fn plate_outside_the_tank_is_refused() {
    refused_set(
        "plate-outside",
        "solitary-plate-2d",
        &["solid.1.min=[3.0, 0.14]", "solid.1.max=[3.3, 0.152]"],
        &["solitary-plate-2d", "solid.1", "lies outside the tank"],
    );
    // above the tank's walls is outside too
    refused_set(
        "plate-above",
        "solitary-plate-2d",
        &["solid.1.min=[1.1, 0.3]", "solid.1.max=[1.4, 0.32]"],
        &["solid.1", "lies outside the tank"],
    );
}

#[test]
fn exact_placement_is_for_a_fixed_solid_inside_the_tank() {
    // the piston moves and may replace a wall: it stays on the lattice
    refused_set(
        "exact-piston",
        "solitary-plate-2d",
        &["solid.0.placement=exact"],
        &["solitary-plate-2d", "solid.0.placement", "fixed solid"],
    );
    // whole layers from min: 74.5 layers of 4 mm round to 75, past the end wall at 2.5 m
    refused_set(
        "exact-beyond",
        "solitary-plate-2d",
        &[
            "l0=0.004",
            "solid.1.min=[2.2015, 0.1414]",
            "solid.1.max=[2.4995, 0.1541]",
        ],
        &["solid.1", "beyond the tank", "whole layers"],
    );
    // a placement that is not one
    refused_set(
        "exact-unknown",
        "solitary-plate-2d",
        &["solid.1.placement=snapped"],
        &["solid[1].placement", "snapped", "`lattice` or `exact`"],
    );
}

#[test]
fn plate_thinner_than_two_layers_is_refused() {
    // the preset built at 2 cm gives its plate two layers (0.04 m); the physical 12.7 mm set
    // on top of it is one layer at that spacing
    refused_set(
        "plate-thin",
        "solitary-plate-2d",
        &["l0=0.02", "solid.1.max=[1.405, 0.1521]"],
        &["solid.1", "at least 2"],
    );
}

#[test]
fn a_reader_that_stops_early_ends_mps_without_a_panic() {
    use std::os::unix::process::ExitStatusExt;
    use std::process::Stdio;
    let s = scratch_dir("closed-pipe");
    let mut child = Command::new(MPS)
        .args(["presets"])
        .current_dir(&s.0)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start mps");
    // the reading end closes before mps has started up and printed
    drop(child.stdout.take());
    let o = child.wait_with_output().expect("mps ends");
    let err = text(&o.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_ne!(o.status.code(), Some(PANIC_EXIT), "{err}");
    // ended by the signal of the closed pipe (or, had it printed in time, a success)
    assert!(
        o.status.signal() == Some(libc::SIGPIPE) || o.status.success(),
        "{:?}: {err}",
        o.status
    );
}

#[test]
fn bench_rounds_alternate_their_order_and_give_the_same_steps() {
    let s = scratch_dir("bench-rounds");
    let o = mps(
        &[
            "bench",
            "dam-break-lobovsky",
            "--set",
            "l0=0.02",
            "--set",
            "end_time=0.05",
            "--threads",
            "1,2",
            "--repeat",
            "3",
        ],
        &s.0,
    );
    assert!(o.status.success(), "bench failed:\n{}", text(&o.stderr));
    let out = text(&o.stdout);
    let lines: Vec<&str> = out.lines().collect();
    // the case, then the host: its logical CPUs as many as this process may use
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    assert!(lines[1].starts_with("host: "), "{out}");
    assert!(
        lines[1].contains(&format!(
            ", {cpus} logical CPU{}, ",
            if cpus == 1 { "" } else { "s" }
        )),
        "{out}"
    );
    // the runs' rows follow the column header, in the order run
    let lines = &lines[1..];
    let runs: Vec<Vec<&str>> = lines[2..8]
        .iter()
        .map(|l| l.split_whitespace().collect())
        .collect();
    let threads: Vec<&str> = runs.iter().map(|r| r[0]).collect();
    assert_eq!(threads, ["1", "2", "2", "1", "1", "2"], "{out}");
    // every run is the same simulation: steps and iterations to the printed digits
    for r in &runs {
        assert_eq!(
            (r[2], r[5], r[6]),
            (runs[0][2], runs[0][5], runs[0][6]),
            "{out}"
        );
    }
    assert!(lines[8].starts_with("median of 3 rounds"), "{out}");
    let two: Vec<&str> = lines[11].split_whitespace().collect();
    assert_eq!(two[0], "2", "{out}");
    let speedup: f64 = two[4].parse().expect("a speed-up");
    assert!(speedup.is_finite() && speedup > 0.0, "{out}");
    // no rounds is refused in words, not a panic
    let o = mps(&["bench", "dam-break-lobovsky", "--repeat", "0"], &s.0);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("--repeat"), "{}", text(&o.stderr));
}

/// The steps column of a bench's first run (the line after the header).
fn bench_steps(out: &str) -> usize {
    let lines: Vec<&str> = out.lines().collect();
    let at = lines
        .iter()
        .position(|l| l.starts_with("threads  particles"))
        .unwrap_or_else(|| panic!("no header in\n{out}"));
    let row: Vec<&str> = lines[at + 1].split_whitespace().collect();
    row[2]
        .parse()
        .unwrap_or_else(|_| panic!("no steps in\n{out}"))
}

/// `mps bench --from DIR` continues the run from its newest checkpoint: it times exactly the
/// steps of the whole bench after the checkpoint's (the run's steps aim at its end alone, as
/// a bench's do, and a restart is the same simulation to the bit, so the step counts agree
/// exactly), says where it started, and refuses a folder that is not a run, a checkpoint at or
/// after the end time, and a case given beside it.
#[test]
fn bench_from_a_checkpoint_times_the_steps_after_it() {
    let s = scratch_dir("bench-from");
    let run = s.path("run");
    let coarse = ["--set", "l0=0.02", "--threads", "1"];
    let o = mps(
        &[
            &["run", "dam-break-lobovsky", "--set", "end_time=0.08"][..],
            &[
                "--set",
                "output.interval=0.08",
                "--set",
                "output.snapshot_times=[]",
            ],
            &[
                "--set",
                "output.checkpoint_steps=7",
                "--out",
                run.to_str().unwrap(),
            ],
            &coarse,
        ]
        .concat(),
        &s.0,
    );
    assert!(o.status.success(), "run failed:\n{}", text(&o.stderr));
    let newest = std::fs::read_dir(run.join("checkpoints"))
        .expect("checkpoints")
        .filter_map(|e| {
            let name = e.ok()?.file_name().into_string().ok()?;
            name.strip_prefix("checkpoint_")?
                .strip_suffix(".mpsck")?
                .parse::<usize>()
                .ok()
        })
        .max()
        .expect("a checkpoint");
    assert!(newest > 0, "checkpoint at step {newest}");
    let whole = mps(
        &[
            &["bench", "dam-break-lobovsky", "--set", "end_time=0.08"][..],
            &coarse,
        ]
        .concat(),
        &s.0,
    );
    assert!(whole.status.success(), "{}", text(&whole.stderr));
    let from = mps(
        &[
            &[
                "bench",
                "--from",
                run.to_str().unwrap(),
                "--set",
                "end_time=0.08",
            ][..],
            &coarse,
        ]
        .concat(),
        &s.0,
    );
    assert!(from.status.success(), "{}", text(&from.stderr));
    let (whole, from) = (text(&whole.stdout), text(&from.stdout));
    assert!(from.contains("from the checkpoint at t = "), "{from}");
    assert_eq!(
        bench_steps(&from),
        bench_steps(&whole) - newest,
        "{whole}\n{from}"
    );
    // refused in words: not a run folder; a checkpoint not before the end; a case beside it
    let o = mps(&["bench", "--from", s.0.to_str().unwrap()], &s.0);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("not a run folder"),
        "{}",
        text(&o.stderr)
    );
    // a run folder without checkpoints
    let bare = s.path("bare");
    std::fs::create_dir_all(&bare).expect("a folder");
    std::fs::copy(run.join("case.toml"), bare.join("case.toml")).expect("the case");
    let o = mps(&["bench", "--from", bare.to_str().unwrap()], &s.0);
    assert!(!o.status.success());
    let err = text(&o.stderr);
    assert!(
        err.contains("cannot bench from") && err.contains("no checkpoint in"),
        "{err}"
    );
    let o = mps(
        &[
            "bench",
            "--from",
            run.to_str().unwrap(),
            "--set",
            "end_time=0.001",
            "--threads",
            "1",
        ],
        &s.0,
    );
    assert!(!o.status.success());
    let err = text(&o.stderr);
    assert!(
        err.contains("cannot bench from") && err.contains("end_time"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    let o = mps(
        &[
            "bench",
            "dam-break-lobovsky",
            "--from",
            run.to_str().unwrap(),
        ],
        &s.0,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("--from"), "{}", text(&o.stderr));
}

#[test]
fn plate_preset_runs_coarse_with_force_probe_and_snapshot() {
    let s = scratch_dir("plate-run");
    let out = s.path("out");
    let o = mps(
        &[
            "run",
            "solitary-plate-2d",
            "--set",
            "l0=0.008",
            "--set",
            "end_time=0.012",
            "--set",
            "output.snapshot_times=[0.005]",
            "--out",
            out.to_str().unwrap(),
            "--threads",
            "1",
        ],
        &s.0,
    );
    assert!(o.status.success(), "run failed:\n{}", text(&o.stderr));
    assert_complete_run_folder(&out);
    let csv = std::fs::read_to_string(out.join("probes/force_plate.csv")).unwrap();
    let mut lines = csv.lines();
    let first = lines.next().unwrap();
    assert!(first.starts_with("# force on body `plate`"), "{first}");
    let filter = lines.next().unwrap();
    assert!(
        filter.starts_with("# filtered: centred moving average") && filter.contains("0.02 s"),
        "{filter}"
    );
    assert_eq!(
        lines.next().unwrap(),
        "time_s,fx_N_per_m,fz_N_per_m,fx_N_per_m_filtered,fz_N_per_m_filtered,\
         fx_N_per_m_reaction,fz_N_per_m_reaction"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect())
        .collect();
    assert!(rows.len() >= 6, "{} rows", rows.len());
    // dry plate: zero force; the filtered columns were filled in at the end
    for r in &rows {
        assert_eq!(r.len(), 7);
        assert!(r[1..].iter().all(|v| *v == 0.0), "{r:?}");
    }
    // the wavemaker has its force file too
    assert!(out.join("probes/force_piston.csv").is_file());
    for f in ["force.png", "gauges.png", "snapshot_0.005.png"] {
        assert!(out.join("plots").join(f).is_file(), "plots/{f} missing");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(summary.get("warnings").is_none(), "{summary}");
    let ev = &summary["events"];
    // extrema of a dry plate are zero; no contact yet
    assert_eq!(ev["fz_max_N_per_m"].as_f64(), Some(0.0), "{ev}");
    assert!(ev.get("first_contact_s").is_none(), "{ev}");
}
