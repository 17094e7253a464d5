//! Binary VTU snapshots (raw appended data) and the PVD collection that indexes them.

use super::atomic;
use crate::dim::to_3d;
use crate::particles::Particles;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

enum Array<'a> {
    F64(&'a str, usize, Vec<f64>),
    I32(&'a str, Vec<i32>),
    I64(&'a str, Vec<i64>),
    U8(&'a str, Vec<u8>),
}

impl Array<'_> {
    fn bytes(&self) -> usize {
        match self {
            Array::F64(_, _, v) => v.len() * 8,
            Array::I32(_, v) => v.len() * 4,
            Array::I64(_, v) => v.len() * 8,
            Array::U8(_, v) => v.len(),
        }
    }
    fn header(&self, offset: usize) -> String {
        let (ty, name, comps) = match self {
            Array::F64(n, c, _) => ("Float64", *n, *c),
            Array::I32(n, _) => ("Int32", *n, 1),
            Array::I64(n, _) => ("Int64", *n, 1),
            Array::U8(n, _) => ("UInt8", *n, 1),
        };
        let name_attr = if name.is_empty() {
            String::new()
        } else {
            format!(" Name=\"{name}\"")
        };
        format!(
            "<DataArray type=\"{ty}\"{name_attr} NumberOfComponents=\"{comps}\" format=\"appended\" offset=\"{offset}\"/>"
        )
    }
    fn write(&self, w: &mut impl Write) -> std::io::Result<()> {
        w.write_all(&(self.bytes() as u64).to_le_bytes())?;
        match self {
            Array::F64(_, _, v) => v.iter().try_for_each(|x| w.write_all(&x.to_le_bytes())),
            Array::I32(_, v) => v.iter().try_for_each(|x| w.write_all(&x.to_le_bytes())),
            Array::I64(_, v) => v.iter().try_for_each(|x| w.write_all(&x.to_le_bytes())),
            Array::U8(_, v) => w.write_all(v),
        }
    }
}

/// Write one snapshot of all particles (2D positions are written as (x, 0, z)), atomically.
pub fn write_vtu<const D: usize>(path: &Path, p: &Particles<D>) -> std::io::Result<()> {
    atomic::write_with(path, false, |w| write_vtu_to(w, p))
}

fn write_vtu_to<const D: usize>(
    w: &mut BufWriter<std::fs::File>,
    p: &Particles<D>,
) -> std::io::Result<()> {
    let n = p.len();
    let flat3 = |v: &[[f64; D]]| -> Vec<f64> { v.iter().flat_map(to_3d).collect() };
    let point_data = [
        Array::F64("velocity", 3, flat3(&p.vel)),
        Array::F64("pressure", 1, p.pressure.clone()),
        Array::F64("number_density", 1, p.n.clone()),
        Array::I32("kind", p.kind.iter().map(|&k| k as i32).collect()),
        Array::I32(
            "free_surface",
            p.surface.iter().map(|&s| s as i32).collect(),
        ),
        Array::I32("body", p.body.clone()),
    ];
    let points = Array::F64("", 3, flat3(&p.pos));
    let cells = [
        Array::I64("connectivity", (0..n as i64).collect()),
        Array::I64("offsets", (1..=n as i64).collect()),
        Array::U8("types", vec![1u8; n]), // VTK_VERTEX
    ];
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
    )?;
    writeln!(
        w,
        "<UnstructuredGrid>\n<Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">"
    )?;
    let mut offset = 0;
    let mut head = |a: &Array, w: &mut BufWriter<std::fs::File>| -> std::io::Result<()> {
        writeln!(w, "{}", a.header(offset))?;
        offset += 8 + a.bytes();
        Ok(())
    };
    writeln!(w, "<PointData Scalars=\"pressure\" Vectors=\"velocity\">")?;
    for a in &point_data {
        head(a, w)?;
    }
    writeln!(w, "</PointData>\n<Points>")?;
    head(&points, w)?;
    writeln!(w, "</Points>\n<Cells>")?;
    for a in &cells {
        head(a, w)?;
    }
    writeln!(w, "</Cells>\n</Piece>\n</UnstructuredGrid>")?;
    write!(w, "<AppendedData encoding=\"raw\">\n_")?;
    for a in point_data
        .iter()
        .chain(std::iter::once(&points))
        .chain(cells.iter())
    {
        a.write(w)?;
    }
    writeln!(w, "\n</AppendedData>\n</VTKFile>")
}

/// The snapshots of a run: `particles/particles_NNNNN.vtu` indexed by `particles.pvd`.
#[derive(Debug, Clone)]
pub struct SnapshotSeries {
    dir: PathBuf,
    entries: Vec<(f64, String)>,
}

impl SnapshotSeries {
    pub fn new(run_dir: &Path) -> std::io::Result<Self> {
        std::fs::create_dir_all(run_dir.join("particles"))?;
        Ok(Self {
            dir: run_dir.to_path_buf(),
            entries: vec![],
        })
    }

    /// A series that already holds `entries` (time, file relative to the run folder), as a
    /// restarted run continues it; rewrites the PVD index.
    pub fn resume(run_dir: &Path, entries: Vec<(f64, String)>) -> std::io::Result<Self> {
        let s = Self {
            dir: run_dir.to_path_buf(),
            entries,
        };
        std::fs::create_dir_all(run_dir.join("particles"))?;
        s.write_index()?;
        Ok(s)
    }

    /// The snapshots written so far: (time, file relative to the run folder).
    pub fn entries(&self) -> &[(f64, String)] {
        &self.entries
    }

    /// Write a snapshot at time `t` and rewrite the PVD index.
    pub fn write<const D: usize>(&mut self, t: f64, p: &Particles<D>) -> std::io::Result<()> {
        let file = format!("particles/particles_{:05}.vtu", self.entries.len());
        write_vtu(&self.dir.join(&file), p)?;
        self.entries.push((t, file));
        self.write_index()
    }

    fn write_index(&self) -> std::io::Result<()> {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n<Collection>\n",
        );
        for (t, f) in &self.entries {
            s.push_str(&format!(
                "<DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"{f}\"/>\n"
            ));
        }
        s.push_str("</Collection>\n</VTKFile>\n");
        atomic::write_bytes(&self.dir.join("particles.pvd"), s.as_bytes(), false)
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}
