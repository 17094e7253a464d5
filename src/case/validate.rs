//! Semantic checks of a case, each failure naming the key and what was expected.

use super::schema::{Case, Motion, Placement, SolidBlock};
use crate::bodies::MotionLaw;
use crate::error::CaseError;

/// Most lattice points (tank with its walls, in l0) a case may have: 5e7 (about 20 GB).
pub const MAX_LATTICE: f64 = 5e7;

/// Check a parsed case; `source` names the file or preset in messages.
pub fn validate(case: &Case, source: &str) -> Result<(), CaseError> {
    let fail = |key: &str, message: String| {
        Err(CaseError::Invalid {
            file: source.to_string(),
            key: key.to_string(),
            message,
        })
    };
    let positive = |key: &str, v: f64| -> Result<(), CaseError> {
        if !(v.is_finite() && v > 0.0) {
            return fail(key, format!("expected a positive number, found {v}"));
        }
        Ok(())
    };
    let wave_height = |key: &str, h: f64, depth: f64| -> Result<(), CaseError> {
        if !(h.is_finite() && h > 0.0 && depth > 0.0 && h / depth <= 0.6) {
            return fail(
                key,
                format!(
                    "a solitary wave needs 0 < H/d <= 0.6 (it breaks above about 0.78); found H = {h} m on d = {depth} m"
                ),
            );
        }
        Ok(())
    };
    if case.dim != 2 && case.dim != 3 {
        return fail("dim", format!("expected 2 or 3, found {}", case.dim));
    }
    let d = case.dim as usize;
    positive("l0", case.l0)?;
    positive("end_time", case.end_time)?;
    if !(case.start_time.is_finite() && case.start_time >= 0.0 && case.start_time < case.end_time) {
        return fail(
            "start_time",
            format!(
                "expected 0 <= start_time < end_time = {}, found {}",
                case.end_time, case.start_time
            ),
        );
    }
    if case.start_time > 0.0
        && let Some(n) = case.solid.iter().position(|b| b.motion != Motion::Fixed)
    {
        return fail(
            &format!("solid.{n}.motion"),
            format!(
                "a moving solid needs start_time = 0 (its motion starts from its rest position at t = 0); found start_time = {}",
                case.start_time
            ),
        );
    }
    positive("fluid.density", case.fluid.density)?;
    if !(case.fluid.viscosity >= 0.0 && case.fluid.viscosity.is_finite()) {
        return fail("fluid.viscosity", "expected a number >= 0".into());
    }
    if !(case.fluid.gravity >= 0.0 && case.fluid.gravity.is_finite()) {
        return fail("fluid.gravity", "expected a number >= 0".into());
    }
    positive("tank.length", case.tank.length)?;
    positive("tank.height", case.tank.height)?;
    if d == 3 {
        positive("tank.width", case.tank.width)?;
    }
    let size: Vec<f64> = if d == 2 {
        vec![case.tank.length, case.tank.height]
    } else {
        vec![case.tank.length, case.tank.width, case.tank.height]
    };
    let axes = if d == 2 { "(x, z)" } else { "(x, y, z)" };
    let l0 = case.l0;
    // where a block must lie: water inside the tank; a moving solid (a wavemaker) touching or
    // overlapping it (it may replace a wall); a fixed solid (a structure) inside it
    #[derive(Clone, Copy, PartialEq)]
    enum Place {
        Water,
        Moving,
        Fixed,
    }
    let check_box = |key: &str,
                     min: &[f64],
                     max: &[f64],
                     place: Place,
                     solid: Option<&SolidBlock>|
     -> Result<(), CaseError> {
        if min.len() != d || max.len() != d {
            return fail(
                key,
                format!(
                    "expected min and max with {d} coordinates {axes}, found {} and {}",
                    min.len(),
                    max.len()
                ),
            );
        }
        for k in 0..d {
            if !(min[k].is_finite() && max[k].is_finite()) {
                return fail(key, "coordinates must be finite numbers".into());
            }
            if max[k] <= min[k] {
                return fail(
                    key,
                    format!(
                        "max must exceed min in every coordinate (coordinate {k}: {} <= {})",
                        max[k], min[k]
                    ),
                );
            }
            if place == Place::Water {
                let across = (max[k] - min[k]) / l0;
                if across < 4.0 - 1e-9 {
                    return fail(
                        key,
                        format!(
                            "l0 = {l0} leaves {:.1} particles across coordinate {k} of this block; at least 4 are needed (decrease l0 or enlarge the block)",
                            across
                        ),
                    );
                }
            } else if let Some(cells) = solid.map(|b| b.axis_cells(k, l0).layers()) {
                // a solid is built on the lattice lines nearest its faces (or on its own, from
                // min): a wall layer on each of two opposite faces needs two cells
                if cells < 2 {
                    return fail(
                        key,
                        format!(
                            "l0 = {l0} builds {cells} particle layers across coordinate {k} of this solid ([{}, {}] rounded to whole layers); at least 2 are needed (decrease l0 or enlarge the block)",
                            min[k], max[k]
                        ),
                    );
                }
            }
            let tol = 1e-9 * size[k];
            let outside = max[k] < -tol || min[k] > size[k] + tol;
            let beyond = min[k] < -tol || max[k] > size[k] + tol;
            let message = match place {
                Place::Water | Place::Fixed if outside => Some("lies outside"),
                Place::Water if beyond => Some("lies outside"),
                Place::Fixed if beyond => Some(
                    "intersects the tank walls (a fixed solid must lie inside the tank; only a moving solid may replace a wall)",
                ),
                Place::Moving if outside => Some("does not touch"),
                _ => None,
            };
            if let Some(what) = message {
                return fail(
                    key,
                    format!(
                        "the block [{}, {}] in coordinate {k} {what} the tank [0, {}]",
                        min[k], max[k], size[k]
                    ),
                );
            }
        }
        Ok(())
    };
    if case.water.is_empty() {
        return fail("water", "expected at least one [[water]] block".into());
    }
    for (n, b) in case.water.iter().enumerate() {
        check_box(&format!("water.{n}"), &b.min, &b.max, Place::Water, None)?;
    }
    for (n, b) in case.solid.iter().enumerate() {
        let fixed = b.motion == Motion::Fixed;
        let place = if fixed { Place::Fixed } else { Place::Moving };
        if !fixed && b.placement == Placement::Exact {
            return fail(
                &format!("solid.{n}.placement"),
                "\"exact\" is for a fixed solid (a moving one stays on the lattice, where it may replace a tank wall); expected \"lattice\"".into(),
            );
        }
        check_box(&format!("solid.{n}"), &b.min, &b.max, place, Some(b))?;
        if b.placement == Placement::Exact {
            // its size is rounded to whole layers from min: the far faces as built must stay
            // inside the tank too
            for k in 0..d {
                let (_, b1) = b.built_faces(k, l0);
                if b1 > size[k] + 1e-9 * size[k] {
                    return fail(
                        &format!("solid.{n}"),
                        format!(
                            "at l0 = {l0} the block is built {} layers across coordinate {k}, to {b1}, beyond the tank's {} (placement = \"exact\" rounds the size to whole layers from min); shorten the block",
                            b.axis_cells(k, l0).layers(),
                            size[k]
                        ),
                    );
                }
            }
        }
        if fixed {
            // a structure above or beside the water must not cut into the still water (the
            // builder would carve the water around it): compare the faces as built
            let cells = |v: f64| (v / l0).round() * l0;
            let gap = 1e-9 * l0;
            for (m, w) in case.water.iter().enumerate() {
                let overlap = (0..d).all(|k| {
                    let (b0, b1) = b.built_faces(k, l0);
                    b0.max(cells(w.min[k])) + gap < b1.min(cells(w.max[k]))
                });
                if overlap {
                    return fail(
                        &format!("solid.{n}"),
                        format!(
                            "the fixed solid `{}` [{:?}, {:?}] overlaps the still water of water.{m} [{:?}, {:?}] (at l0 = {l0}); a fixed solid must lie clear of the water (e.g. a plate above the still-water level)",
                            b.name, b.min, b.max, w.min, w.max
                        ),
                    );
                }
            }
        }
        if b.name.trim().is_empty() {
            return fail(
                &format!("solid.{n}.name"),
                "expected a non-empty name".into(),
            );
        }
        let key = format!("solid.{n}.motion");
        match &b.motion {
            Motion::Fixed | Motion::Table { .. } => {}
            Motion::Goring {
                height,
                depth,
                start,
                ..
            } => {
                wave_height(&format!("{key}.height"), *height, case.depth_or(*depth))?;
                if !(start.is_finite() && *start >= 0.0) {
                    return fail(&format!("{key}.start"), "expected a time >= 0 (s)".into());
                }
            }
            Motion::Sinusoidal {
                stroke,
                period,
                start,
                ramp,
            } => {
                positive(&format!("{key}.stroke"), *stroke)?;
                positive(&format!("{key}.period"), *period)?;
                if !(start.is_finite() && *start >= 0.0 && ramp.is_finite() && *ramp >= 0.0) {
                    return fail(&key, "expected start and ramp >= 0 (s)".into());
                }
            }
        }
        if let Err(message) = MotionLaw::from_spec(&b.motion, case) {
            return fail(&key, message);
        }
    }
    if let Some(init) = &case.initial.solitary {
        wave_height("initial.solitary.height", init.height, case.depth())?;
        if !(init.crest >= 0.0 && init.crest <= case.tank.length) {
            return fail(
                "initial.solitary.crest",
                format!(
                    "expected an x inside the tank [0, {}], found {}",
                    case.tank.length, init.crest
                ),
            );
        }
        if case.depth() + init.height > case.tank.height {
            return fail(
                "initial.solitary.height",
                "the crest would rise above the tank walls".into(),
            );
        }
    }
    if let Some(pert) = &case.initial.perturbation
        && !(pert.amplitude.is_finite() && pert.amplitude >= 0.0 && pert.amplitude <= 0.01)
    {
        return fail(
            "initial.perturbation.amplitude",
            format!(
                "expected a fraction of l0 in [0, 0.01], found {}",
                pert.amplitude
            ),
        );
    }
    let mut names: Vec<&str> = vec![];
    if case.probes.front {
        names.push("front");
    }
    for (n, g) in case.probes.gauge.iter().enumerate() {
        let key = format!("probes.gauge.{n}");
        if !(g.x >= 0.0 && g.x <= case.tank.length) {
            return fail(
                &format!("{key}.x"),
                format!(
                    "the gauge at x = {} lies outside the tank [0, {}]",
                    g.x, case.tank.length
                ),
            );
        }
        if let Some(y) = g.y {
            if d == 2 {
                return fail(&format!("{key}.y"), "a 2D case has no y".into());
            }
            if !(y >= 0.0 && y <= case.tank.width) {
                return fail(
                    &format!("{key}.y"),
                    format!(
                        "the gauge at y = {y} lies outside the tank [0, {}]",
                        case.tank.width
                    ),
                );
            }
        }
        names.push(&g.name);
    }
    for p in &case.probes.pressure {
        names.push(&p.name);
    }
    for (n, name) in names.iter().enumerate() {
        if name.trim().is_empty() || name.contains(['/', '\\']) {
            return fail(
                "probes",
                format!("probe name `{name}`: expected a non-empty file name"),
            );
        }
        if names[..n].contains(name) {
            return fail(
                "probes",
                format!("two probes are called `{name}` (each writes probes/<name>.csv)"),
            );
        }
    }
    let m = &case.method;
    if !(m.re_number_density >= 1.5 && m.re_number_density <= 5.0) {
        return fail(
            "method.re_number_density",
            "expected a radius between 1.5 and 5 (in l0)".into(),
        );
    }
    for (key, v) in [
        ("method.re_laplacian_2d", m.re_laplacian_2d),
        ("method.re_laplacian_3d", m.re_laplacian_3d),
    ] {
        if !(1.5..=6.0).contains(&v) {
            return fail(key, "expected a radius between 1.5 and 6 (in l0)".into());
        }
    }
    if !(0.0..=1.0).contains(&m.gamma) {
        return fail(
            "method.gamma",
            format!("expected a weight in [0, 1], found {}", m.gamma),
        );
    }
    if !(m.compressibility >= 0.0 && m.compressibility.is_finite()) {
        return fail("method.compressibility", "expected a number >= 0".into());
    }
    if !(m.surface.beta > 0.0 && m.surface.beta <= 1.0) {
        return fail("method.surface.beta", "expected a value in (0, 1]".into());
    }
    if !(m.courant > 0.0 && m.courant <= 1.0) {
        return fail("method.courant", "expected a value in (0, 1]".into());
    }
    if !(m.dt_max >= 0.0 && m.dt_max.is_finite()) {
        return fail(
            "method.dt_max",
            "expected a number >= 0 (0: automatic)".into(),
        );
    }
    if !(m.solver.tolerance > 0.0 && m.solver.tolerance < 1.0) {
        return fail(
            "method.solver.tolerance",
            "expected a value in (0, 1)".into(),
        );
    }
    if m.solver.max_iterations == 0 {
        return fail("method.solver.max_iterations", "expected at least 1".into());
    }
    for (key, theta) in [
        ("method.solver.sa_theta", m.solver.sa_theta),
        ("method.solver.sa_theta_3d", m.solver.sa_theta_3d),
    ] {
        if !(0.0..1.0).contains(&theta) {
            return fail(key, "expected a value in [0, 1)".into());
        }
    }
    if !(1..=8).contains(&m.solver.sa_smoother_degree) {
        return fail("method.solver.sa_smoother_degree", "expected 1 to 8".into());
    }
    if !(1..=4000).contains(&m.solver.sa_coarse_size) {
        return fail(
            "method.solver.sa_coarse_size",
            "expected 1 to 4000 (the coarsest level is a dense matrix)".into(),
        );
    }
    let cost = m.solver.sa_build_cost;
    if !(cost >= 0.0 && cost.is_finite()) {
        return fail(
            "method.solver.sa_build_cost",
            "expected a number >= 0 (iterations; 0: no renewal rule)".into(),
        );
    }
    for (key, max, growth) in [
        ("amg", m.solver.amg_max_reuse, m.solver.amg_rebuild_growth),
        ("sa", m.solver.sa_max_reuse, m.solver.sa_rebuild_growth),
    ] {
        if max == 0 {
            return fail(
                &format!("method.solver.{key}_max_reuse"),
                "expected at least 1 (1: a new hierarchy every step)".into(),
            );
        }
        if !(growth >= 1.0 && growth.is_finite()) {
            return fail(
                &format!("method.solver.{key}_rebuild_growth"),
                "expected a number >= 1 (a ratio of iteration counts)".into(),
            );
        }
    }
    let sh = &m.shifting;
    if !(sh.coefficient >= 0.0
        && sh.max_shift >= 0.0
        && sh.agitated_coefficient >= 0.0
        && sh.agitated_courant >= 0.0)
    {
        return fail(
            "method.shifting",
            "expected coefficient, agitated_coefficient, agitated_courant and max_shift >= 0"
                .into(),
        );
    }
    if !(case.output.interval >= 0.0 && case.output.interval.is_finite()) {
        return fail(
            "output.interval",
            "expected a number >= 0 (0: no snapshots)".into(),
        );
    }
    positive("output.probe_interval", case.output.probe_interval)?;
    if !(case.output.checkpoint_wall_s >= 0.0 && case.output.checkpoint_wall_s.is_finite()) {
        return fail(
            "output.checkpoint_wall_s",
            "expected a number of seconds >= 0 (0: no checkpoints by wall time)".into(),
        );
    }
    // the lattice of the tank with its walls: refuse what no machine could hold
    let layers = 2.0 * case.wall_layers() as f64;
    let cells: f64 = (0..d).map(|k| size[k] / case.l0 + layers).product();
    if cells.is_nan() || cells > MAX_LATTICE {
        return fail(
            "l0",
            format!(
                "l0 = {} m makes a lattice of {cells:.3e} points over the tank; at most {MAX_LATTICE:.0e} are allowed (increase l0)",
                case.l0
            ),
        );
    }
    for (n, pr) in case.probes.pressure.iter().enumerate() {
        let key = format!("probes.pressure.{n}.position");
        if pr.position.len() != d {
            return fail(&key, format!("expected {d} coordinates {axes}"));
        }
        for k in 0..d {
            if !(pr.position[k] >= 0.0 && pr.position[k] <= size[k]) {
                return fail(
                    &key,
                    format!(
                        "coordinate {k} = {} lies outside the tank [0, {}]",
                        pr.position[k], size[k]
                    ),
                );
            }
        }
        if pr.radius.is_nan() || pr.radius < 0.0 {
            return fail(
                &format!("probes.pressure.{n}.radius"),
                "expected a number >= 0".into(),
            );
        }
    }
    Ok(())
}
