//! The VTU snapshots and the PVD index of a run are read back by the real VTK library
//! (Python `vtk`), with the point count and arrays the run reported.
//!
//! Needs a Python with `vtk` (MPS_PYTHON, else `python3`); `bash .ci/run` (which calls
//! tools/setup-tests.sh) installs it. Without it this test fails rather than skips, so that a
//! CI machine without VTK cannot pass unnoticed.

use std::path::{Path, PathBuf};
use std::process::Command;

const MPS: &str = env!("CARGO_BIN_EXE_mps");

/// Reads `particles.pvd` with an XML parser (the PVD format is plain XML; VTK's own PVD reader
/// lives in ParaView, not in the `vtk` package), then every listed VTU with
/// vtkXMLUnstructuredGridReader, and also through vtkXMLGenericDataObjectReader (which must
/// recognise the file type by itself). Prints one JSON document. Any VTK error or warning
/// raised while reading makes the script exit non-zero.
const READER: &str = r#"
import json, sys, os
import xml.etree.ElementTree as ET
import vtk

run = sys.argv[1]
messages = []
class Catch:
    def __call__(self, obj, event):
        messages.append(event)
def watched(reader):
    catch = Catch()
    reader.AddObserver("ErrorEvent", catch)
    reader.AddObserver("WarningEvent", catch)
    return reader

def counts(a):
    c = {}
    for i in range(a.GetNumberOfTuples()):
        v = str(int(a.GetTuple1(i)))
        c[v] = c.get(v, 0) + 1
    return c

root = ET.parse(os.path.join(run, "particles.pvd")).getroot()
assert root.tag == "VTKFile" and root.get("type") == "Collection", root.attrib
sets = root.find("Collection").findall("DataSet")
out = {"vtk_version": vtk.vtkVersion.GetVTKVersion(), "datasets": []}
for ds in sets:
    path = os.path.join(run, ds.get("file"))
    r = watched(vtk.vtkXMLUnstructuredGridReader())
    r.SetFileName(path)
    r.Update()
    g = r.GetOutput()
    pd = g.GetPointData()
    arrays = {}
    for k in range(pd.GetNumberOfArrays()):
        a = pd.GetArray(k)
        lo, hi = a.GetRange(-1) if a.GetNumberOfComponents() > 1 else a.GetRange(0)
        arrays[a.GetName()] = {
            "components": a.GetNumberOfComponents(),
            "tuples": a.GetNumberOfTuples(),
            "min": lo,
            "max": hi,
            "counts": counts(a)
                if a.GetNumberOfComponents() == 1 and a.GetDataType() in (vtk.VTK_INT, vtk.VTK_LONG, vtk.VTK_LONG_LONG) else None,
        }
    pts = g.GetPoints()
    bounds = g.GetBounds()
    gen = watched(vtk.vtkXMLGenericDataObjectReader())
    gen.SetFileName(path)
    gen.Update()
    go = gen.GetOutput()
    out["datasets"].append({
        "file": ds.get("file"),
        "timestep": float(ds.get("timestep")),
        "points": g.GetNumberOfPoints(),
        "cells": g.GetNumberOfCells(),
        "cell_type": g.GetCellType(0) if g.GetNumberOfCells() else None,
        "point_type": pts.GetDataType() if pts else None,
        "bounds": list(bounds),
        "arrays": arrays,
        "generic_class": go.GetClassName() if go else None,
        "generic_points": go.GetNumberOfPoints() if go else None,
    })
out["messages"] = messages
print(json.dumps(out))
sys.exit(1 if messages else 0)
"#;

fn python() -> String {
    std::env::var("MPS_PYTHON").unwrap_or_else(|_| "python3".to_string())
}

fn require_vtk(py: &str) {
    let o = Command::new(py).args(["-c", "import vtk"]).output();
    let ok = matches!(&o, Ok(o) if o.status.success());
    if !ok {
        let why = match o {
            Ok(o) => String::from_utf8_lossy(&o.stderr).into_owned(),
            Err(e) => format!("cannot start `{py}`: {e}"),
        };
        panic!(
            "the Python VTK library is not importable with `{py}` (set MPS_PYTHON to choose the interpreter).\n\
             Run the test set-up first: `bash .ci/run` (or `bash tools/setup-tests.sh`), which installs it.\n{why}"
        );
    }
}

struct Scratch(PathBuf);
impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn run_tiny_case(dir: &Path) -> serde_json::Value {
    let out = dir.join("run");
    let o = Command::new(MPS)
        .args([
            "run",
            "still-water",
            "--set",
            "l0=0.01",
            "--set",
            "end_time=0.02",
            "--set",
            "output.interval=0.01",
            "--threads",
            "1",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .expect("run mps");
    assert!(
        o.status.success(),
        "mps run failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn vtk_reads_the_snapshots_and_the_index() {
    let py = python();
    require_vtk(&py);
    let dir = std::env::temp_dir().join(format!("mps-vtk-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let _guard = Scratch(dir.clone());

    let summary = run_tiny_case(&dir);
    assert_eq!(summary["status"], "completed");
    let total = summary["particles"]["total"].as_u64().unwrap() as usize;
    let fluid = summary["particles"]["fluid"].as_u64().unwrap() as usize;
    let wall = summary["particles"]["wall"].as_u64().unwrap() as usize;
    let dummy = summary["particles"]["dummy"].as_u64().unwrap() as usize;
    assert_eq!(fluid + wall + dummy, total);

    let run = dir.join("run");
    let o = Command::new(&py)
        .args(["-c", READER, run.to_str().unwrap()])
        .output()
        .expect("run python");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "VTK reading failed (status {:?}):\nstdout: {stdout}\nstderr: {}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
    let res: serde_json::Value = serde_json::from_str(&stdout).expect("the reader prints JSON");
    let sets = res["datasets"].as_array().unwrap();

    // snapshots at t = 0, 0.01, 0.02 (interval 0.01 up to end_time 0.02, both ends included);
    // the times are written with Rust's shortest round-trip formatting: compare to 1e-12 s.
    let times: Vec<f64> = sets
        .iter()
        .map(|d| d["timestep"].as_f64().unwrap())
        .collect();
    assert_eq!(times.len(), 3, "PVD time steps {times:?}");
    for (t, want) in times.iter().zip([0.0, 0.01, 0.02]) {
        assert!((t - want).abs() < 1e-12, "PVD time steps {times:?}");
    }

    for d in sets {
        let f = d["file"].as_str().unwrap();
        assert_eq!(
            d["points"].as_u64().unwrap() as usize,
            total,
            "{f}: point count"
        );
        // one VTK_VERTEX (type 1) per particle
        assert_eq!(
            d["cells"].as_u64().unwrap() as usize,
            total,
            "{f}: cell count"
        );
        assert_eq!(d["cell_type"].as_u64(), Some(1), "{f}: cell type");
        // the generic reader identifies the file as an unstructured grid with the same points
        assert_eq!(d["generic_class"], "vtkUnstructuredGrid", "{f}");
        assert_eq!(d["generic_points"].as_u64().unwrap() as usize, total, "{f}");
        // 2D positions are written as (x, 0, z): y bounds exactly 0
        let b: Vec<f64> = d["bounds"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert_eq!((b[2], b[3]), (0.0, 0.0), "{f}: y bounds {b:?}");
        // the tank is 0.5 m long and 0.16 m high, with 3 solid layers of 0.01 m outside
        assert!(
            b[0] > -0.05 && b[1] < 0.55 && b[4] > -0.05 && b[5] < 0.2,
            "{f}: bounds {b:?}"
        );

        let arrays = &d["arrays"];
        for (name, comps) in [
            ("velocity", 3),
            ("pressure", 1),
            ("number_density", 1),
            ("kind", 1),
            ("free_surface", 1),
            ("body", 1),
        ] {
            let a = &arrays[name];
            assert!(
                a.is_object(),
                "{f}: no point array `{name}` (arrays: {arrays})"
            );
            assert_eq!(
                a["components"].as_u64(),
                Some(comps),
                "{f}: `{name}` components"
            );
            assert_eq!(
                a["tuples"].as_u64().unwrap() as usize,
                total,
                "{f}: `{name}` tuples"
            );
        }
        // value -> number of particles, of an integer array
        let counts = |name: &str| -> std::collections::BTreeMap<i64, usize> {
            arrays[name]["counts"]
                .as_object()
                .unwrap_or_else(|| panic!("{f}: `{name}` is not an integer array"))
                .iter()
                .map(|(k, v)| (k.parse().unwrap(), v.as_u64().unwrap() as usize))
                .collect()
        };
        let distinct = |name: &str| -> Vec<i64> { counts(name).into_keys().collect() };
        let kinds = counts("kind");
        assert!(
            kinds.keys().all(|k| [0, 1, 2].contains(k)),
            "{f}: kind values {kinds:?}"
        );
        // the counts of each kind are those of the summary (fluid 0, wall 1, dummy 2)
        let by_kind = |k| kinds.get(&k).copied().unwrap_or(0);
        assert_eq!(
            (by_kind(0), by_kind(1), by_kind(2)),
            (fluid, wall, dummy),
            "{f}: particles per kind"
        );
        let surf = distinct("free_surface");
        assert!(
            surf.iter().all(|s| [0, 1].contains(s)),
            "{f}: free_surface values {surf:?}"
        );
        // body: -1 for fluid, 0 for the tank (the only body)
        assert_eq!(distinct("body"), vec![-1, 0], "{f}: body values");
        // number density of a tank-filling case lies between a lone particle (0) and a few n0
        let n_max = arrays["number_density"]["max"].as_f64().unwrap();
        assert!(
            n_max > 0.0 && n_max < 3.0 * 4.91598,
            "{f}: number density max {n_max}"
        );
        // still water starts at rest and barely moves within 0.02 s (|V| << sqrt(g d) ~ 1 m/s)
        let v_max = arrays["velocity"]["max"].as_f64().unwrap();
        assert!(
            v_max.is_finite() && v_max < 0.5,
            "{f}: |velocity| max {v_max}"
        );
    }
    // t = 0: every particle at rest
    assert_eq!(sets[0]["arrays"]["velocity"]["max"].as_f64(), Some(0.0));
}
