//! Particles from a case: water blocks on the lattice, the tank as wall + dummy layers, solid
//! blocks with a wall layer on every face and dummies inside (method.md section 2).

use super::schema::{AxisCells, Case};
use crate::bodies::MotionLaw;
use crate::particles::{Kind, Particles};
use crate::waves::{SolitaryWave, apply_solitary};
use std::collections::HashSet;

/// What the builder made.
#[derive(Debug, Clone)]
pub struct Built<const D: usize> {
    pub particles: Particles<D>,
    /// Body names; a solid particle's `body` indexes this list. Body 0 is the tank.
    pub bodies: Vec<String>,
}

/// Visit every integer point of the box lo..hi (hi exclusive).
pub(crate) fn for_each_point<const D: usize>(
    lo: [i64; D],
    hi: [i64; D],
    mut f: impl FnMut([i64; D]),
) {
    if (0..D).any(|k| hi[k] <= lo[k]) {
        return;
    }
    let mut idx = lo;
    loop {
        f(idx);
        let mut k = 0;
        loop {
            idx[k] += 1;
            if idx[k] < hi[k] {
                break;
            }
            idx[k] = lo[k];
            k += 1;
            if k == D {
                return;
            }
        }
    }
}

fn cell_range<const D: usize>(min: &[f64], max: &[f64], l0: f64) -> ([i64; D], [i64; D]) {
    let mut lo = [0i64; D];
    let mut hi = [0i64; D];
    for k in 0..D {
        lo[k] = (min[k] / l0).round() as i64;
        hi[k] = (max[k] / l0).round() as i64;
    }
    (lo, hi)
}

fn position<const D: usize>(idx: [i64; D], l0: f64) -> [f64; D] {
    let mut p = [0.0; D];
    for k in 0..D {
        p[k] = (idx[k] as f64 + 0.5) * l0;
    }
    p
}

/// The tank's inner ends along x (m): 0 and its length, or further out where a moving solid
/// (a paddle) takes the water past an end: then the end is behind the solid's farthest
/// position, so that the floor (and in 3D the side walls) reach under all of its sweep and no
/// tank wall stands where it passes.
pub(crate) fn swept_ends(case: &Case) -> (f64, f64) {
    let (mut x_lo, mut x_hi) = (0.0f64, case.tank.length);
    for block in &case.solid {
        let Ok(law) = MotionLaw::from_spec(&block.motion, case) else {
            continue;
        };
        let (back, ahead) = law.displacement_range(case.end_time);
        let (f0, f1) = block.axis_cells(0, case.l0).faces(case.l0);
        // water in front of its +x face follows it back to f1 + back, water behind its -x
        // face forward to f0 + ahead
        if f1 + back < -1e-9 * case.l0 {
            x_lo = x_lo.min(f0 + back);
        }
        if f0 + ahead > case.tank.length + 1e-9 * case.l0 {
            x_hi = x_hi.max(f1 + ahead);
        }
    }
    (x_lo, x_hi)
}

/// Inner size of the tank, (x, z) or (x, y, z).
fn tank_size<const D: usize>(case: &Case) -> Vec<f64> {
    let mut s = vec![case.tank.length; D];
    if D == 3 {
        s[1] = case.tank.width;
    }
    s[D - 1] = case.tank.height;
    s
}

/// Move every fluid particle by an offset of at most `amplitude` (m) along each axis, drawn
/// from a hash of (`member`, particle, axis) (SplitMix64); member 0 moves nothing.
fn perturb<const D: usize>(p: &mut Particles<D>, member: u32, amplitude: f64) {
    if member == 0 {
        return;
    }
    let mix = |mut z: u64| {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    };
    for i in 0..p.len() {
        if p.kind[i] != Kind::Fluid {
            continue;
        }
        for k in 0..D {
            let h = mix(mix(u64::from(member)) ^ ((i as u64) << 2 | k as u64));
            // uniform in [-1, 1)
            let u = (h >> 11) as f64 / (1u64 << 52) as f64 - 1.0;
            p.pos[i][k] += amplitude * u;
        }
    }
}

/// Build the particles of a validated case (the case's `dim` must equal D).
pub fn build<const D: usize>(case: &Case) -> Built<D> {
    assert_eq!(
        case.dim as usize, D,
        "case dimension and solver dimension differ"
    );
    let l0 = case.l0;
    let mut p = Particles::<D>::default();
    let mut bodies = vec!["tank".to_string()];

    // solid blocks first, so water can avoid them
    let mut solid_cells: HashSet<[i64; D]> = HashSet::new();
    for (b, block) in case.solid.iter().enumerate() {
        let body = (b + 1) as i32;
        bodies.push(block.name.clone());
        let axes: [AxisCells; D] = std::array::from_fn(|k| block.axis_cells(k, l0));
        let (lo, hi) = (axes.map(|a| a.lo), axes.map(|a| a.hi));
        // a face on the tank floor is not exposed to fluid
        let on_floor = axes[D - 1].faces(l0).0.abs() < 1e-9 * l0;
        let below = |idx: &[i64; D], k: usize| {
            if k == D - 1 && on_floor {
                i64::MAX
            } else {
                idx[k] - lo[k]
            }
        };
        for_each_point(lo, hi, |idx| {
            // depth below the nearest exposed face(s), and the inward normal of those faces
            let mut depth = i64::MAX;
            for k in 0..D {
                depth = depth.min(below(&idx, k)).min(hi[k] - 1 - idx[k]);
            }
            let mut normal = [0.0; D];
            for k in 0..D {
                if below(&idx, k) == depth {
                    normal[k] += 1.0;
                }
                if hi[k] - 1 - idx[k] == depth {
                    normal[k] -= 1.0;
                }
            }
            let at: [f64; D] = std::array::from_fn(|k| axes[k].origin + (idx[k] as f64 + 0.5) * l0);
            // the water's cell the particle sits in (its own, on the lattice)
            solid_cells.insert(at.map(|x| (x / l0).floor() as i64));
            let kind = if depth == 0 { Kind::Wall } else { Kind::Dummy };
            p.push(at, kind, body, normal);
        });
    }

    // water
    let mut water_cells: HashSet<[i64; D]> = HashSet::new();
    for block in &case.water {
        let (lo, hi) = cell_range::<D>(&block.min, &block.max, l0);
        for_each_point(lo, hi, |idx| {
            if !solid_cells.contains(&idx) && water_cells.insert(idx) {
                p.push(position(idx, l0), Kind::Fluid, -1, [0.0; D]);
            }
        });
    }

    // a solitary wave in the tank: lattice cells up to the wave's surface, the theory's velocity
    if let Some(init) = case.initial.solitary {
        let wave = SolitaryWave::new(init.height, case.depth(), case.fluid.gravity, init.theory);
        let (mut lo, mut hi) = cell_range::<D>(&vec![0.0; D], &tank_size::<D>(case), l0);
        lo[D - 1] = (case.depth() / l0).round() as i64;
        hi[D - 1] = ((case.depth() + init.height) / l0).ceil() as i64 + 1;
        for_each_point(lo, hi, |idx| {
            let x = position(idx, l0);
            let top = case.depth() + wave.eta(x[0] - init.crest);
            if x[D - 1] < top && !solid_cells.contains(&idx) && water_cells.insert(idx) {
                p.push(x, Kind::Fluid, -1, [0.0; D]);
            }
        });
        apply_solitary(&mut p, &wave, init.crest);
    }
    if let Some(pert) = case.initial.perturbation {
        perturb(&mut p, pert.member, pert.amplitude * l0);
    }

    // the tank: an open box of `layers` solid layers around the inner region, its floor (and in
    // 3D its side walls) lengthened behind a paddle that swings back past the tank's end
    let layers = case.wall_layers() as i64;
    let mut n = [0i64; D];
    n[0] = (case.tank.length / l0).round() as i64;
    if D == 3 {
        n[1] = (case.tank.width / l0).round() as i64;
    }
    n[D - 1] = (case.tank.height / l0).round() as i64;
    let (x_lo, x_hi) = swept_ends(case);
    let mut inner_lo = [0i64; D];
    let mut inner_hi = n;
    if x_lo < 0.0 {
        inner_lo[0] = (x_lo / l0).floor() as i64;
    }
    if x_hi > case.tank.length {
        inner_hi[0] = (x_hi / l0).ceil() as i64;
    }
    let mut lo = [-layers; D];
    let mut hi = [0i64; D];
    for k in 0..D {
        lo[k] = inner_lo[k] - layers;
        hi[k] = inner_hi[k] + layers;
    }
    hi[D - 1] = n[D - 1]; // open at the top
    for_each_point(lo, hi, |idx| {
        let mut depth = [0i64; D];
        for k in 0..D {
            if idx[k] < inner_lo[k] {
                depth[k] = inner_lo[k] - idx[k];
            } else if idx[k] >= inner_hi[k] && k != D - 1 {
                depth[k] = idx[k] - inner_hi[k] + 1;
            }
        }
        let dmax = *depth.iter().max().unwrap();
        if dmax == 0 || solid_cells.contains(&idx) {
            return;
        }
        // inward normal (into the wall) of the faces the particle lies behind
        let mut normal = [0.0; D];
        for k in 0..D {
            if depth[k] > 0 {
                normal[k] = if idx[k] < inner_lo[k] { -1.0 } else { 1.0 };
            }
        }
        let kind = if dmax == 1 { Kind::Wall } else { Kind::Dummy };
        p.push(position(idx, l0), kind, 0, normal);
    });
    Built {
        particles: p,
        bodies,
    }
}

#[cfg(test)]
mod tests {
    use super::build;
    use crate::case::load_spec;
    use crate::particles::Kind;

    /// A paddle at the tank's end that swings back past it (sinusoidal, stroke 0.08 m) gets the
    /// floor under all of its sweep: a wall layer facing up from its farthest rear face to the
    /// tank, no tank wall where it passes; a Goring piston, which only moves forward, leaves
    /// the tank as it was.
    #[test]
    fn the_floor_runs_under_a_paddles_sweep() {
        let l0 = 0.01;
        let mk = |motion: &str| {
            let sets = [
                format!("l0={l0}"),
                "tank.length=1.0".to_string(),
                "water.0.max=[1.0,0.114]".to_string(),
                "probes.gauge=[]".to_string(),
                format!("solid.0.motion={motion}"),
            ];
            let case = load_spec("solitary-wave", &sets).expect("a case");
            crate::case::validate(&case, "test").expect("valid");
            build::<2>(&case).particles
        };
        let sine = mk("{law = \"sinusoidal\", stroke = 0.08, period = 1.0}");
        let goring = mk("{law = \"goring\", height = 0.0343}");
        // the floor's top layer (z = -l0/2) of the tank (body 0)
        let floor = |p: &crate::particles::Particles<2>| -> Vec<(f64, Kind, [f64; 2])> {
            (0..p.len())
                .filter(|&i| p.body[i] == 0 && (p.pos[i][1] + 0.5 * l0).abs() < 1e-9)
                .map(|i| (p.pos[i][0], p.kind[i], p.normal[i]))
                .collect()
        };
        // behind the tank's end, under the sweep (the paddle's rear face goes back to -0.08 m)
        for (x, kind, normal) in floor(&sine) {
            if (-0.08..0.0).contains(&x) {
                assert_eq!(
                    (kind, normal),
                    (Kind::Wall, [0.0, -1.0]),
                    "floor at x = {x}"
                );
            }
        }
        let under = floor(&sine)
            .iter()
            .filter(|f| (-0.08..0.0).contains(&f.0))
            .count();
        assert_eq!(under, 8, "eight floor particles behind the tank's end");
        // no tank particle above the floor within the sweep
        assert!(
            (0..sine.len()).all(|i| sine.body[i] != 0
                || sine.pos[i][1] < 0.0
                || !(-0.08..0.0).contains(&sine.pos[i][0])),
            "no tank wall in the sweep"
        );
        // the Goring piston's tank: the floor stops 3 layers behind the end, as without a paddle
        let behind = floor(&goring).iter().map(|f| f.0).fold(f64::MAX, f64::min);
        assert!((behind - (-2.5 * l0)).abs() < 1e-9, "floor from {behind}");
        // without a sweep past its far end the tank keeps its length in whole layers, rounded
        // (1.0037 m at 1 cm: 100 layers, the far wall's first layer centred at 1.005 m)
        let sets = [
            format!("l0={l0}"),
            "tank.length=1.0037".to_string(),
            "water.0.max=[1.0,0.114]".to_string(),
            "probes.gauge=[]".to_string(),
        ];
        let case = load_spec("solitary-wave", &sets).expect("a case");
        let p = build::<2>(&case).particles;
        let far = (0..p.len())
            .filter(|&i| p.body[i] == 0 && p.kind[i] == Kind::Wall && p.pos[i][1] > 0.0)
            .map(|i| p.pos[i][0])
            .fold(f64::MIN, f64::max);
        assert!((far - 1.005).abs() < 1e-9, "far wall at {far}");
    }

    /// A block placed exactly has its faces at `min` and its size in whole layers, a wall layer
    /// on its faces with the normals into it; on the lattice its faces move to the nearest
    /// lattice lines.
    #[test]
    fn an_exact_block_has_its_faces_at_min_and_whole_layers() {
        let l0 = 0.004;
        // (placement, faces as built [x0, z0, x1, z1], wall particles): exact, 0.305 m and
        // 12.7 mm from min in 76 and 3 layers; lattice, 77 and 4 layers between the nearest lines
        for (placement, want, walls) in [
            (
                "exact",
                [1.1013, 0.1414, 1.1013 + 0.304, 0.1414 + 0.012],
                2 * 76 + 2,
            ),
            ("lattice", [1.1, 0.140, 1.408, 0.156], 2 * 77 + 2 * 2),
        ] {
            let sets = [
                format!("l0={l0}"),
                "solid.1.min=[1.1013, 0.1414]".to_string(),
                "solid.1.max=[1.4063, 0.1541]".to_string(),
                format!("solid.1.placement={placement}"),
            ];
            let case = load_spec("solitary-plate-2d", &sets).expect("a case");
            crate::case::validate(&case, "test").expect("valid");
            let p = build::<2>(&case).particles;
            let plate: Vec<usize> = (0..p.len()).filter(|&i| p.body[i] == 2).collect();
            let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
            for &i in &plate {
                for k in 0..2 {
                    lo[k] = lo[k].min(p.pos[i][k] - 0.5 * l0);
                    hi[k] = hi[k].max(p.pos[i][k] + 0.5 * l0);
                }
            }
            let got = [lo[0], lo[1], hi[0], hi[1]];
            let near = |a: f64, b: f64| (a - b).abs() < 1e-12;
            assert!(
                (0..4).all(|k| near(got[k], want[k])),
                "{placement}: {got:?}"
            );
            let wall: Vec<usize> = plate
                .into_iter()
                .filter(|&i| p.kind[i] == Kind::Wall)
                .collect();
            assert_eq!(wall.len(), walls, "{placement}");
            for i in wall {
                // half a layer inside each face its normal points away from
                let n = p.normal[i];
                for k in 0..2 {
                    let inside = if n[k] > 0.0 {
                        p.pos[i][k] - lo[k]
                    } else if n[k] < 0.0 {
                        hi[k] - p.pos[i][k]
                    } else {
                        continue;
                    };
                    assert!(near(inside, 0.5 * l0), "{placement}: particle {i}, {n:?}");
                }
            }
        }
    }

    /// A member's offsets: none for member 0; for another, every fluid particle moved by at most
    /// the amplitude along each axis, not all by zero, the same in a second build and other
    /// than another member's; the solids where they were.
    #[test]
    fn a_perturbed_member_moves_its_fluid_by_at_most_the_amplitude() {
        let built = |member: u32| {
            let sets = [
                "l0=0.02".to_string(),
                format!("initial.perturbation.member={member}"),
                "initial.perturbation.amplitude=1e-3".to_string(),
            ];
            build::<2>(&load_spec("still-water", &sets).expect("a case")).particles
        };
        let (base, one, again, two) = (built(0), built(1), built(1), built(2));
        let amplitude = 1e-3 * 0.02;
        let mut moved = 0;
        for i in 0..base.len() {
            let d = [0, 1].map(|k| one.pos[i][k] - base.pos[i][k]);
            if base.kind[i] == Kind::Fluid {
                assert!(
                    d.iter().all(|x| x.abs() <= amplitude),
                    "particle {i}: {d:?}"
                );
                moved += usize::from(d.iter().any(|&x| x != 0.0));
            } else {
                assert_eq!(d, [0.0, 0.0], "solid particle {i}");
            }
        }
        assert!(moved > base.len() / 2, "{moved} of {} moved", base.len());
        assert_eq!(one.pos, again.pos);
        assert_ne!(one.pos, two.pos);
        let plain = build::<2>(&load_spec("still-water", &["l0=0.02".into()]).unwrap()).particles;
        assert_eq!(plain.pos, base.pos, "member 0 is the unperturbed case");
    }
}
