//! Built-in cases (names are stable: interface.md).

use super::schema::*;
use crate::method::{MethodParams, Scheme};
use crate::waves::Theory;

/// Name and one-line description of every preset.
pub const PRESETS: &[(&str, &str)] = &[
    (
        "still-water",
        "case 1: still water 0.114 m deep in a 0.5 m tank, hydrostatics (2D, l0 = 5 mm, 10 s)",
    ),
    (
        "dam-break",
        "case 2: dam break of Martin & Moyce / Koshizuka & Oka, column a = 0.146 m, 2a high (2D, l0 = a/40)",
    ),
    (
        "dam-break-lobovsky",
        "case 2b: dam break of Lobovsky et al. 2014, column 0.6 x 0.3 m in a 1.61 m tank (2D, l0 = 5 mm)",
    ),
    (
        "solitary-wave",
        "case 3: solitary wave H = 0.0343 m on d = 0.114 m from a Goring piston, gauges at 0.61 and 1.10 m (2D, l0 = 2 mm)",
    ),
    (
        "solitary-plate-2d",
        "case 4: the case-3 wave on a fixed flat plate 0.0254 m above the still water, leading edge at 1.10 m; forces on the plate (2D, l0 = 2 mm)",
    ),
    (
        "solitary-plate-3d",
        "case 5: the case-4 plate, 0.1 m wide and centred, in a 0.2 m wide tank with side walls; forces and the wetted top (3D, l0 = 6 mm; paper 2 mm)",
    ),
    (
        "solitary-plate-2d-near",
        "cases 4-5 started near the plate: the wave placed as a third-order solitary wave where the piston's is at 1.30 s, tank shortened to 1.8 m, to 2.4 s (2D reference of the 3D one, l0 = 8 mm)",
    ),
    (
        "solitary-plate-3d-near",
        "case 5 started near the plate: the wave placed as a third-order solitary wave where the piston's is at 1.30 s, tank shortened to 1.8 m, to 2.4 s (3D, l0 = 8 mm)",
    ),
];

/// Default spacing of the `-near` variants of cases 4-5.
pub const PLATE_NEAR_L0: f64 = 0.008;

/// Default spacing of `solitary-plate-3d` (case 5): the finest that runs here in about an
/// hour (issue 5): 433,140 particles, underside 24 mm and top 36 mm above the water as built
/// 0.114 m deep (README, "Case 5"; 8 mm took 14 min on 2 threads at stop 22, 5 mm would take
/// about twice the hour). The paper's 2 mm needs ~7 million particles.
pub const PLATE_3D_L0: f64 = 0.006;

/// A preset by name, at its own spacing.
pub fn preset(name: &str) -> Option<Case> {
    preset_at(name, None)
}

/// A preset by name, built at spacing `l0` (its own where `None`). What a preset derives from
/// its spacing (the plate's least thickness of two layers, the near variants' crest position
/// from the still water as built) follows `l0`, so `--set l0=...` gives the case the preset
/// function builds at that spacing, not the default case with only its spacing changed.
pub fn preset_at(name: &str, l0: Option<f64>) -> Option<Case> {
    let at = |default: f64| l0.unwrap_or(default);
    match name {
        "still-water" => Some(still_water(2, at(0.005))),
        "dam-break" => Some(dam_break(0.146, at(0.146 / 40.0))),
        "dam-break-lobovsky" => Some(dam_break_lobovsky(at(0.005))),
        "solitary-wave" => Some(solitary_wave(2, at(0.002))),
        "solitary-plate-2d" => Some(solitary_plate(2, at(0.002))),
        "solitary-plate-3d" => Some(solitary_plate(3, at(PLATE_3D_L0))),
        "solitary-plate-2d-near" => Some(solitary_plate_near(2, at(PLATE_NEAR_L0))),
        "solitary-plate-3d-near" => Some(solitary_plate_near(3, at(PLATE_NEAR_L0))),
        _ => None,
    }
}

fn base(name: &str, description: &str, dim: u8, l0: f64, end_time: f64, tank: Tank) -> Case {
    Case {
        name: name.into(),
        description: description.into(),
        dim,
        l0,
        end_time,
        start_time: 0.0,
        scheme: Scheme::Default,
        fluid: FluidProps::default(),
        tank,
        water: vec![],
        solid: vec![],
        initial: InitialConditions::default(),
        method: MethodParams::default(),
        output: OutputParams::default(),
        probes: Probes::default(),
    }
}

/// Point or box corner from (x, y, z), dropping y in 2D.
fn pt(dim: u8, x: f64, y: f64, z: f64) -> Vec<f64> {
    if dim == 2 { vec![x, z] } else { vec![x, y, z] }
}

/// Case 1: still water, depth 0.114 m in a tank 0.5 m long (0.2 m wide in 3D).
pub fn still_water(dim: u8, l0: f64) -> Case {
    let (length, depth, width) = (0.5, 0.114, if dim == 3 { 0.2 } else { 0.0 });
    let mut c = base(
        "still-water",
        PRESETS[0].1,
        dim,
        l0,
        10.0,
        Tank {
            length,
            height: 0.16,
            width,
            wall_layers: 0,
        },
    );
    c.water.push(Block {
        min: pt(dim, 0.0, 0.0, 0.0),
        max: pt(dim, length, width, depth),
    });
    c.output.interval = 0.5;
    c.output.probe_interval = 0.01;
    c.probes.pressure.push(PressureProbe {
        name: "mid_depth".into(),
        position: pt(dim, 0.5 * length, 0.5 * width, 0.5 * depth),
        radius: 0.0,
    });
    c
}

/// Case 2: a column of width a and height 2a at the left wall of a tank 5a long.
pub fn dam_break(a: f64, l0: f64) -> Case {
    dam_break_dim(2, a, l0, 0.0)
}

/// Case 2 in D dimensions; `width` is the tank width in 3D (the column spans it).
pub fn dam_break_dim(dim: u8, a: f64, l0: f64, width: f64) -> Case {
    let mut c = base(
        "dam-break",
        PRESETS[1].1,
        dim,
        l0,
        // past T = t sqrt(2 g / a) = 3.8, where the front reaches the far wall
        3.8 / (2.0 * 9.81 / a).sqrt(),
        Tank {
            length: 5.0 * a,
            height: 3.0 * a,
            width,
            wall_layers: 0,
        },
    );
    c.water.push(Block {
        min: pt(dim, 0.0, 0.0, 0.0),
        max: pt(dim, a, width, 2.0 * a),
    });
    c.output.interval = 0.02;
    c.output.probe_interval = 0.0025;
    c.probes.front = true;
    c.probes.pressure.push(PressureProbe {
        name: "right_wall_bottom".into(),
        position: pt(dim, 5.0 * a, 0.5 * width, 0.02 * a),
        radius: 0.0,
    });
    c
}

/// Case 2b: Lobovsky et al. 2014, column 0.6 m long and 0.3 m high, tank 1.61 m long.
pub fn dam_break_lobovsky(l0: f64) -> Case {
    let mut c = base(
        "dam-break-lobovsky",
        PRESETS[2].1,
        2,
        l0,
        1.0,
        Tank {
            length: 1.61,
            height: 0.6,
            width: 0.0,
            wall_layers: 0,
        },
    );
    c.water.push(Block {
        min: vec![0.0, 0.0],
        max: vec![0.6, 0.3],
    });
    c.output.interval = 0.05;
    c.output.probe_interval = 0.001;
    c.probes.front = true;
    c.probes.pressure.push(PressureProbe {
        name: "sensor_1".into(),
        position: vec![1.61, 0.003],
        radius: 0.0,
    });
    c
}

/// Still-water depth, wave height and piston thickness of cases 3-5 (paper section 2.1).
pub const SOLITARY_DEPTH: f64 = 0.114;
pub const SOLITARY_HEIGHT: f64 = 0.0343;
const PISTON_THICKNESS: f64 = 0.04;

/// Case 3: a Goring piston at x = 0 makes a solitary wave H = 0.0343 m on d = 0.114 m, fluid to
/// the closed end wall at x = 2.5 m; gauges at 0.61 m and 1.10 m (0.2 m wide in 3D).
pub fn solitary_wave(dim: u8, l0: f64) -> Case {
    let width = if dim == 3 { 0.2 } else { 0.0 };
    let (length, height) = (2.5, 0.25);
    let mut c = base(
        "solitary-wave",
        PRESETS[3].1,
        dim,
        l0,
        2.5,
        Tank {
            length,
            height,
            width,
            wall_layers: 0,
        },
    );
    c.water.push(Block {
        min: pt(dim, 0.0, 0.0, 0.0),
        max: pt(dim, length, width, SOLITARY_DEPTH),
    });
    // the piston replaces the tank's end wall at x = 0; it rests on the floor
    c.solid.push(SolidBlock {
        name: "piston".into(),
        min: pt(dim, -PISTON_THICKNESS, 0.0, 0.0),
        max: pt(dim, 0.0, width, height),
        placement: Placement::Lattice,
        motion: Motion::Goring {
            height: SOLITARY_HEIGHT,
            depth: 0.0,
            start: 0.0,
            theory: Theory::First,
        },
    });
    for x in [0.61, 1.10] {
        c.probes.gauge.push(GaugeSpec {
            name: format!("gauge_{x:.2}"),
            x,
            y: None,
        });
    }
    c.output.interval = 0.05;
    c.output.probe_interval = 0.002;
    c
}

/// The plate of cases 4-5 (Seiffert, Hayatdavoodi & Ertekin 2014, the laboratory's inch values):
/// length along x, thickness, clearance of its underside above the still water, leading edge.
pub const PLATE_LENGTH: f64 = 0.305;
pub const PLATE_THICKNESS: f64 = 0.0127;
pub const PLATE_CLEARANCE: f64 = 0.0254;
pub const PLATE_LEADING_EDGE: f64 = 1.10;
/// Width of the plate in 3D (case 5), centred in the 0.2 m wide tank.
pub const PLATE_WIDTH_3D: f64 = 0.1;
/// The paper's stages t0..t4 (s from the piston's start, its Fig. 4-6): first contact, water
/// over the top and overturning, the jump in Fz, green water, the crest leaving.
pub const PLATE_PAPER_TIMES: [f64; 5] = [1.575, 1.75, 1.8, 2.0, 2.35];

/// Case 4 (2D) and case 5 (3D): case 3 plus a fixed flat plate, its underside at z = d + s,
/// leading edge at x = 1.10 m, to 2.6 s; particle plots at the paper's t0..t4.
///
/// The still water is built as whole layers (`Case::depth`); the plate is placed on its own
/// lattice (`placement = "exact"`) with its underside at the clearance s above the water *as
/// built*, its leading edge at 1.10 m and (3D) centred across the tank, its thickness, length
/// and width rounded to whole layers (at least 2 across the thickness, a wall layer on each
/// face; `--set l0=...` rebuilds it at that spacing). Snapped to the water's lattice instead,
/// the clearance was 24 mm at 4 mm and 26 mm at 2 mm, and the impact is very sensitive to it:
/// the 4 mm plate raised by 4 mm made first contact 0.037 s later and the Fz peak 6.5 against
/// 22.7 N/m (about 9 ms of first contact a millimetre, so the 2 mm between those builds was
/// worth about 0.019 s):
///
/// | l0 | water as built | underside | clearance | thickness | top above the water | x (leading - trailing) |
/// |---|---|---|---|---|---|---|
/// | 0.002 | 0.114 | 0.1394 | 0.0254 | 0.012 (6 l0) | 0.0374 | 1.100 - 1.404 |
/// | 0.004 | 0.116 | 0.1414 | 0.0254 | 0.012 (3 l0) | 0.0374 | 1.100 - 1.404 |
/// | 0.006 | 0.114 | 0.1394 | 0.0254 | 0.012 (2 l0) | 0.0374 | 1.100 - 1.406 |
/// | 0.008 | 0.112 | 0.1374 | 0.0254 | 0.016 (2 l0) | 0.0414 | 1.100 - 1.404 |
///
/// At l0 coarser than 8.5 mm the thickness would round to a single layer; the plate is then given
/// 2 l0 (at l0 = 1 cm: 0.02), the least a solid needs.
///
/// In 3D the tank is 0.2 m wide and the plate spans y = 0.05 to 0.15 m: its width in whole layers,
/// centred (at 8 mm: 13 layers, 0.048 - 0.152; at 6 mm 17 layers, 0.049 - 0.151).
pub fn solitary_plate(dim: u8, l0: f64) -> Case {
    let mut c = solitary_wave(dim, l0);
    c.name = format!("solitary-plate-{dim}d");
    c.description = if dim == 2 {
        PRESETS[4].1.into()
    } else {
        PRESETS[5].1.into()
    };
    // whole layers across the width, centred in the tank
    let width = (PLATE_WIDTH_3D / l0).round() * l0;
    let (y0, y1) = (0.5 * (c.tank.width - width), 0.5 * (c.tank.width + width));
    // the clearance above the still water as built (the water's top on the lattice), the plate
    // on its own lattice from its underside, leading edge and low-y side: its clearance, leading
    // edge and centring are exact at every l0 (on the water's lattice they moved by up to l0/2:
    // at 4 mm the underside sat 24 mm above the water, at 2 mm 26 mm)
    let z0 = c.depth() + PLATE_CLEARANCE;
    c.solid.push(SolidBlock {
        name: "plate".into(),
        min: pt(dim, PLATE_LEADING_EDGE, y0, z0),
        max: pt(
            dim,
            PLATE_LEADING_EDGE + PLATE_LENGTH,
            y1,
            z0 + PLATE_THICKNESS.max(2.0 * l0),
        ),
        placement: Placement::Exact,
        motion: Motion::Fixed,
    });
    c.end_time = 2.6;
    c.output.snapshot_times = PLATE_PAPER_TIMES.to_vec();
    if dim == 3 {
        // two steps of 1.5 ms at the Courant limit at l0 = 8 mm (a 2 ms interval cuts them to
        // 1 ms), three of 1 ms at 6 mm; the particles every 0.03 s, on the probe samples
        c.output.probe_interval = 0.003;
        c.output.interval = 0.03;
    }
    c
}

/// Start time of the `-near` variants (s): the time their initial wave stands for.
pub const PLATE_NEAR_START: f64 = 1.30;
/// Tank length of the `-near` variants (m).
pub const PLATE_NEAR_LENGTH: f64 = 1.8;

/// Cases 4 (2D) and 5 (3D) started near the plate, `start` s after the piston's start: no
/// piston, the tank `length` m long, and a third-order solitary wave of the same height whose
/// crest stands where the piston's crest is at `start`, x = S/2 + c (start - T/2) (the Goring
/// piston on the still water as built, its celerity c), the run's clock starting at `start`.
/// At start = 1.30 s and l0 = 8 mm the crest is at x = 0.67 m, 0.43 m before the plate's
/// leading edge (eta there 10 % of H, 3 mm; the underside is 24 mm above the water); the
/// tank's end at 1.8 m reflects the wave's front, which comes back to the plate's trailing edge
/// after about 2.2 s (a few per cent of H until t4 = 2.35 s).
///
/// Everything else (plate, gauges, snapshot times) is case 4/5's, the end 2.4 s, the probes
/// sampled every 3 ms and the particles written every 0.03 s (as the 3D preset: two steps of
/// 1.5 ms at the Courant limit at l0 = 8 mm; a 2 ms interval would cut them to 1 ms).
pub fn solitary_plate_near_at(dim: u8, l0: f64, start: f64, length: f64) -> Case {
    let mut c = solitary_plate(dim, l0);
    c.name = format!("solitary-plate-{dim}d-near");
    c.description = PRESETS[if dim == 2 { 6 } else { 7 }].1.into();
    c.solid.retain(|b| b.motion == Motion::Fixed);
    c.tank.length = length;
    c.water[0].max[0] = length;
    let piston = crate::waves::GoringPiston::new(SOLITARY_HEIGHT, c.depth(), c.fluid.gravity, 0.0);
    let crest = 0.5 * piston.stroke() + piston.wave.celerity() * (start - 0.5 * piston.duration());
    c.initial.solitary = Some(SolitaryInit {
        height: SOLITARY_HEIGHT,
        crest,
        theory: crate::waves::Theory::Third,
    });
    c.start_time = start;
    c.end_time = 2.4;
    c.output.probe_interval = 0.003;
    c.output.interval = 0.03;
    c
}

/// [`solitary_plate_near_at`] at the presets' start (1.30 s) and tank length (1.8 m).
pub fn solitary_plate_near(dim: u8, l0: f64) -> Case {
    solitary_plate_near_at(dim, l0, PLATE_NEAR_START, PLATE_NEAR_LENGTH)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::Kind;

    /// The plate as built: (x of the leading and trailing faces, underside, top), from the
    /// centres of its wall particles.
    fn plate_faces(l0: f64) -> (f64, f64, f64, f64) {
        let c = solitary_plate(2, l0);
        let built = crate::case::build::<2>(&c);
        let p = &built.particles;
        let (mut x0, mut x1, mut z0, mut z1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for i in 0..p.len() {
            if p.body[i] == 2 && p.kind[i] == Kind::Wall {
                x0 = x0.min(p.pos[i][0] - 0.5 * l0);
                x1 = x1.max(p.pos[i][0] + 0.5 * l0);
                z0 = z0.min(p.pos[i][1] - 0.5 * l0);
                z1 = z1.max(p.pos[i][1] + 0.5 * l0);
            }
        }
        (x0, x1, z0, z1)
    }

    #[test]
    fn plate_presets_validate_and_the_near_wave_stands_where_the_pistons_is() {
        for name in [
            "solitary-plate-3d",
            "solitary-plate-2d-near",
            "solitary-plate-3d-near",
        ] {
            let c = preset(name).expect(name);
            crate::case::validate(&c, name).expect(name);
        }
        // the initial crest is where the piston's crest is at the start time
        let near = solitary_plate_near(3, PLATE_NEAR_L0);
        let piston = crate::waves::ExpectedWave::of(&solitary_plate(3, PLATE_NEAR_L0)).unwrap();
        let init = near.initial.solitary.unwrap();
        assert!((piston.crest_time(init.crest) - PLATE_NEAR_START).abs() < 1e-9);
        assert_eq!(near.solid.len(), 1, "no piston");
        assert_eq!(near.start_time, PLATE_NEAR_START);
        // a moving solid needs the clock to start at 0
        let mut bad = solitary_plate(2, 0.004);
        bad.start_time = 1.0;
        let e = crate::case::validate(&bad, "test").unwrap_err().to_string();
        assert!(
            e.contains("solid.0.motion") && e.contains("start_time"),
            "{e}"
        );
        // at l0 = 1 cm the plate is given two layers
        let c = solitary_plate(3, 0.01);
        assert!((c.solid[1].max[2] - c.solid[1].min[2] - 0.02).abs() < 1e-12);
    }

    #[test]
    fn the_plate_is_built_as_documented() {
        // (l0, water as built, underside, top, trailing and leading edges): the table of
        // `solitary_plate`
        for (l0, d, z0, z1, x1, x0) in [
            (0.002, 0.114, 0.1394, 0.1514, 1.404, 1.1),
            (0.004, 0.116, 0.1414, 0.1534, 1.404, 1.1),
            (0.006, 0.114, 0.1394, 0.1514, 1.406, 1.1),
            (0.008, 0.112, 0.1374, 0.1534, 1.404, 1.1),
        ] {
            let c = solitary_plate(2, l0);
            assert!(
                (c.depth() - d).abs() < 1e-12,
                "l0 {l0}: depth {}",
                c.depth()
            );
            let f = plate_faces(l0);
            let near = |a: f64, b: f64| (a - b).abs() < 1e-9;
            assert!(
                near(f.0, x0) && near(f.1, x1) && near(f.2, z0) && near(f.3, z1),
                "l0 {l0}: {f:?}"
            );
            crate::case::validate(&c, "test").expect("valid at every documented l0");
        }
    }

    #[test]
    fn a_preset_with_its_spacing_set_is_the_preset_built_at_that_spacing() {
        let set = |l0: f64| vec![format!("l0={l0}")];
        for (name, dim) in [("solitary-plate-2d-near", 2), ("solitary-plate-3d-near", 3)] {
            // the default spacing's plate is 2 layers (16 mm) thick: at 4 mm it is the
            // physical 12.7 mm, and the wave starts where the 4 mm piston's crest is
            let c = crate::case::load_spec(name, &set(0.004)).unwrap();
            let built = solitary_plate_near(dim, 0.004);
            assert_eq!(c.solid, built.solid, "{name}");
            assert_eq!(c.initial, built.initial, "{name}");
            let top = c.solid[0].max[dim as usize - 1] - c.solid[0].min[dim as usize - 1];
            assert!((top - PLATE_THICKNESS).abs() < 1e-12, "{name}: {top}");
            let default = preset(name).unwrap();
            let thick =
                default.solid[0].max[dim as usize - 1] - default.solid[0].min[dim as usize - 1];
            assert!(
                (thick - 2.0 * PLATE_NEAR_L0).abs() < 1e-12,
                "{name}: {thick}"
            );
        }
        // the last valid spacing wins; a value that is not one is left to the validation
        let c = crate::case::load_spec("solitary-plate-3d", &[set(0.004), set(0.01)].concat());
        assert_eq!(c.unwrap().solid, solitary_plate(3, 0.01).solid);
        let e = crate::case::load_spec("solitary-plate-3d", &set(-0.004)).unwrap_err();
        assert!(e.to_string().contains("l0"), "{e}");
        for name in PRESETS.iter().map(|p| p.0) {
            let c = crate::case::load_spec(name, &set(0.01)).unwrap();
            assert_eq!(c.l0, 0.01, "{name}");
        }
    }
}
