//! Built-in cases (names are stable: interface.md).

use super::schema::*;
use crate::method::{MethodParams, Scheme};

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
];

/// A preset by name.
pub fn preset(name: &str) -> Option<Case> {
    match name {
        "still-water" => Some(still_water(2, 0.005)),
        "dam-break" => Some(dam_break(0.146, 0.146 / 40.0)),
        "dam-break-lobovsky" => Some(dam_break_lobovsky()),
        "solitary-wave" => Some(solitary_wave(2, 0.002)),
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
pub fn dam_break_lobovsky() -> Case {
    let mut c = base(
        "dam-break-lobovsky",
        PRESETS[2].1,
        2,
        0.005,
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
        motion: Motion::Goring {
            height: SOLITARY_HEIGHT,
            depth: 0.0,
            start: 0.0,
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
