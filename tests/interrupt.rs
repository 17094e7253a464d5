//! A real signal (issue 7): SIGTERM makes the `mps` binary write a checkpoint and exit with
//! 128 + 15, and `mps run --restart` finishes with the same outputs, to the last bit, as an
//! uninterrupted run; SIGKILL at any moment never leaves a truncated CSV, VTU, PVD or summary
//! (every file is written under a temporary name and renamed).

mod common;

use common::compare_runs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const MPS: &str = env!("CARGO_BIN_EXE_mps");
/// The dam break at a / 20 to 0.2 s: about 4 s on one core, 5 snapshots.
const SETS: [&str; 4] = [
    "l0=0.0073",
    "end_time=0.2",
    "output.interval=0.04",
    "output.probe_interval=0.002",
];

fn folder(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("mps-signal-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn start(dir: &Path) -> Child {
    let mut cmd = Command::new(MPS);
    cmd.args(["run", "dam-break", "--threads", "1", "--out"])
        .arg(dir);
    for s in SETS {
        cmd.args(["--set", s]);
    }
    cmd.stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Wait until `file` exists (the run got that far), at most 60 s.
fn wait_for(file: &Path, child: &mut Child) {
    let t0 = Instant::now();
    while !file.exists() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before {}",
            file.display()
        );
        assert!(t0.elapsed() < Duration::from_secs(60), "timed out");
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn signal(child: &Child, sig: i32) {
    // SAFETY: kill(2) on the pid of a child we spawned and have not reaped
    let r = unsafe { libc::kill(child.id() as i32, sig) };
    assert_eq!(r, 0, "kill failed");
}

#[test]
fn sigterm_checkpoints_and_the_restart_matches_the_uninterrupted_run() {
    let full = folder("full");
    let mut c = start(&full);
    assert!(
        c.wait().unwrap().success(),
        "the uninterrupted run completes"
    );

    let part = folder("part");
    let mut c = start(&part);
    wait_for(&part.join("particles/particles_00001.vtu"), &mut c);
    signal(&c, libc::SIGTERM);
    let out = c.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(128 + 15),
        "exit code; stderr:\n{err}"
    );
    assert!(err.contains("interrupted by signal 15"), "{err}");
    let ck = mps::checkpoint::list(&part);
    assert_eq!(ck.len(), 1, "one checkpoint, written at the signal");
    let summary = std::fs::read_to_string(part.join("summary.json")).unwrap();
    assert!(summary.contains("\"status\": \"failed: interrupted by signal 15"));

    let r = Command::new(MPS)
        .args(["run", "--threads", "1", "--restart"])
        .arg(&part)
        .output()
        .unwrap();
    assert!(
        r.status.success(),
        "the restart completes: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    compare_runs(&full, &part, &[]);
    // a restart of a changed case is refused with the key named
    let r = Command::new(MPS)
        .args(["run", "--restart"])
        .arg(&part)
        .args(["--set", "end_time=0.3"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(!r.status.success());
    assert!(err.contains("`end_time`"), "{err}");
    for d in [full, part] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// Is a VTU file whole: its appended data has exactly the bytes the headers announce?
fn vtu_is_whole(path: &Path) -> bool {
    let bytes = std::fs::read(path).unwrap();
    let mark = b"<AppendedData encoding=\"raw\">\n_";
    let Some(at) = bytes
        .windows(mark.len())
        .position(|w| w == mark)
        .map(|p| p + mark.len())
    else {
        return false;
    };
    let mut k = at;
    // 10 arrays: each a u64 byte count and the bytes
    for _ in 0..10 {
        if k + 8 > bytes.len() {
            return false;
        }
        let n = u64::from_le_bytes(bytes[k..k + 8].try_into().unwrap()) as usize;
        k += 8 + n;
    }
    bytes.get(k..) == Some(b"\n</AppendedData>\n</VTKFile>\n".as_slice())
}

#[test]
fn sigkill_never_leaves_a_truncated_file() {
    for (n, wait_vtu) in [1usize, 2, 3].into_iter().enumerate() {
        let dir = folder(&format!("kill{n}"));
        let mut c = start(&dir);
        wait_for(
            &dir.join(format!("particles/particles_{wait_vtu:05}.vtu")),
            &mut c,
        );
        std::thread::sleep(Duration::from_millis(7 * n as u64));
        signal(&c, libc::SIGKILL);
        c.wait().unwrap();
        let files = common::run_files(&dir);
        assert!(!files.is_empty());
        for f in files
            .iter()
            .filter(|f| !f.to_string_lossy().ends_with(".tmp"))
        {
            let path = dir.join(f);
            match f.extension().and_then(|e| e.to_str()) {
                Some("csv") => {
                    let (cols, rows) = mps::output::read_csv(&path)
                        .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
                    assert!(!cols.is_empty());
                    assert!(rows.iter().all(|r| r.1.len() == cols.len()));
                }
                Some("vtu") => assert!(vtu_is_whole(&path), "{} is truncated", f.display()),
                Some("pvd") => {
                    let s = std::fs::read_to_string(&path).unwrap();
                    assert!(s.ends_with("</VTKFile>\n"), "pvd truncated");
                    for part in s.split("file=\"").skip(1) {
                        let name = part.split('"').next().unwrap();
                        assert!(
                            dir.join(name).is_file(),
                            "pvd names {name}, which is missing"
                        );
                    }
                }
                Some("toml") => {
                    let s = std::fs::read_to_string(&path).unwrap();
                    assert!(
                        toml::from_str::<toml::Table>(&s).is_ok(),
                        "case.toml truncated"
                    );
                }
                Some("json") => {
                    let s = std::fs::read_to_string(&path).unwrap();
                    assert!(serde_json::from_str::<serde_json::Value>(&s).is_ok());
                }
                _ => {}
            }
        }
        let _ = std::fs::remove_dir_all(dir);
    }
}
