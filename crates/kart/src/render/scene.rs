//! The scene's mesh, built once per track: the road with alternating kerbs, stars, floating
//! blocks beside the track; split into chunks that the camera can cull.

use bytemuck::{Pod, Zeroable};

use crate::track::Track;

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
/// A vertex as the shader reads it: position in metres (z up) and linear colour.
pub(super) struct Vertex {
    position: [f32; 3],
    colour: [f32; 3],
}

fn rgb(c: [u8; 3]) -> [f32; 3] {
    c.map(|v| f32::from(v) / 255.0)
}

/// A small deterministic generator for scenery positions.
fn scatter(state: &mut u64) -> f32 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*state >> 40) as f32) / ((1u64 << 24) as f32)
}

/// A block's face: four corners and how brightly it is lit.
type Face = ([f32; 3], [f32; 3], [f32; 3], [f32; 3], f32);

/// Two triangles `a b c`, `a c d`.
fn quad(
    out: &mut Vec<Vertex>,
    a: [f32; 3],
    b: [f32; 3],
    c: [f32; 3],
    d: [f32; 3],
    colour: [f32; 3],
) {
    for p in [a, b, c, a, c, d] {
        out.push(Vertex {
            position: p,
            colour,
        });
    }
}

/// The scene's triangles: road, kerbs, stars, floating blocks.
pub(super) fn scene(track: &Track) -> Vec<Vertex> {
    let samples = track.samples();
    let n = samples.len();
    let c = track.colours;
    let mut out = Vec::new();
    // Points across the road at sample k: `u` from -1 (right edge) to 1 (left edge).
    let across = |k: usize, u: f64| -> [f32; 3] {
        let s = &samples[k % n];
        let half = s.width / 2.0;
        let (nx, ny) = (-s.heading.sin(), s.heading.cos());
        let z = s.z + u * half * s.bank.to_radians().tan();
        [
            (s.x + nx * u * half) as f32,
            (s.y + ny * u * half) as f32,
            z as f32,
        ]
    };
    let segment = 4; // samples per segment: 2 m
    let kerb_fraction = |k: usize| 0.6 / samples[k % n].width.max(1.2) * 2.0;
    for (i, k) in (0..n).step_by(segment).enumerate() {
        let next = k + segment;
        let shade = if i % 4 < 2 { 1.0 } else { 0.93 };
        let road = rgb(c.road).map(|v| v * shade);
        let (fk, fn_) = (1.0 - kerb_fraction(k), 1.0 - kerb_fraction(next));
        quad(
            &mut out,
            across(k, -fk),
            across(k, fk),
            across(next, fn_),
            across(next, -fn_),
            road,
        );
        let kerb = rgb(c.kerb[i % 2]);
        quad(
            &mut out,
            across(k, fk),
            across(k, 1.0),
            across(next, 1.0),
            across(next, fn_),
            kerb,
        );
        quad(
            &mut out,
            across(k, -1.0),
            across(k, -fk),
            across(next, -fn_),
            across(next, -1.0),
            kerb,
        );
    }
    let (cx, cy) = samples.iter().fold((0.0, 0.0), |(x, y), s| {
        (x + s.x / n as f64, y + s.y / n as f64)
    });
    let mut seed = imitation::seed::salt::KART_SCENERY ^ n as u64;
    // Stars: small triangles on a large sphere around the track.
    for _ in 0..350 {
        let (u, v) = (
            scatter(&mut seed) * 2.0 - 1.0,
            scatter(&mut seed) * std::f32::consts::TAU,
        );
        let r = (1.0 - u * u).sqrt();
        let dir = [r * v.cos(), r * v.sin(), u];
        let centre = [
            cx as f32 + 900.0 * dir[0],
            cy as f32 + 900.0 * dir[1],
            900.0 * dir[2],
        ];
        let side = if dir[2].abs() < 0.9 {
            [0.0, 0.0, 1.0]
        } else {
            [1.0, 0.0, 0.0]
        };
        let a = [
            dir[1] * side[2] - dir[2] * side[1],
            dir[2] * side[0] - dir[0] * side[2],
            dir[0] * side[1] - dir[1] * side[0],
        ];
        let b = [
            dir[1] * a[2] - dir[2] * a[1],
            dir[2] * a[0] - dir[0] * a[2],
            dir[0] * a[1] - dir[1] * a[0],
        ];
        let size = 2.5 + 3.0 * scatter(&mut seed);
        let p = |s: f32, t: f32| {
            [
                centre[0] + size * (s * a[0] + t * b[0]),
                centre[1] + size * (s * a[1] + t * b[1]),
                centre[2] + size * (s * a[2] + t * b[2]),
            ]
        };
        let glow = 0.75 + 0.25 * scatter(&mut seed);
        for q in [p(-1.0, -1.0), p(1.0, -1.0), p(0.0, 1.0)] {
            out.push(Vertex {
                position: q,
                colour: [glow, glow, glow * 0.95],
            });
        }
    }
    // Floating blocks beside the road every 40 m, alternating sides.
    let step = (40.0 / (track.length() / n as f64)) as usize;
    for (i, k) in (0..n).step_by(step.max(1)).enumerate() {
        let s = &samples[k];
        let side = if i % 2 == 0 { 1.0 } else { -1.0 };
        let offset = s.width / 2.0 + 8.0 + 10.0 * f64::from(scatter(&mut seed));
        let (nx, ny) = (-s.heading.sin(), s.heading.cos());
        let centre = [
            (s.x + nx * side * offset) as f32,
            (s.y + ny * side * offset) as f32,
            (s.z - 2.0 + 6.0 * f64::from(scatter(&mut seed))) as f32,
        ];
        let half = 1.5 + 1.5 * scatter(&mut seed);
        let hue = [
            0.35 + 0.3 * scatter(&mut seed),
            0.3 + 0.2 * scatter(&mut seed),
            0.45 + 0.3 * scatter(&mut seed),
        ];
        let corner = |dx: f32, dy: f32, dz: f32| {
            [
                centre[0] + dx * half,
                centre[1] + dy * half,
                centre[2] + dz * half,
            ]
        };
        // Six faces, shaded so that edges read.
        let faces: [Face; 6] = [
            (
                corner(-1., -1., 1.),
                corner(1., -1., 1.),
                corner(1., 1., 1.),
                corner(-1., 1., 1.),
                1.0,
            ),
            (
                corner(-1., -1., -1.),
                corner(-1., 1., -1.),
                corner(1., 1., -1.),
                corner(1., -1., -1.),
                0.45,
            ),
            (
                corner(-1., -1., -1.),
                corner(1., -1., -1.),
                corner(1., -1., 1.),
                corner(-1., -1., 1.),
                0.8,
            ),
            (
                corner(-1., 1., -1.),
                corner(-1., 1., 1.),
                corner(1., 1., 1.),
                corner(1., 1., -1.),
                0.7,
            ),
            (
                corner(-1., -1., -1.),
                corner(-1., -1., 1.),
                corner(-1., 1., 1.),
                corner(-1., 1., -1.),
                0.6,
            ),
            (
                corner(1., -1., -1.),
                corner(1., 1., -1.),
                corner(1., 1., 1.),
                corner(1., -1., 1.),
                0.9,
            ),
        ];
        for (a, b, cc, d, light) in faces {
            quad(&mut out, a, b, cc, d, hue.map(|h| h * light));
        }
    }
    out
}

/// Vertices per culling chunk: 8 road segments (16 m), or 48 star or block triangles. Finer
/// chunks cull more of what is out of view (llvmpipe shades every vertex of a draw); culling
/// only what is wholly outside the frustum never changes a pixel.
const CHUNK: usize = 8 * 18;

/// A run of the vertex buffer with the sphere that bounds it.
#[derive(Clone, Copy, Debug)]
pub(super) struct Chunk {
    /// The run's first vertex and its length.
    pub(super) first: u32,
    pub(super) count: u32,
    /// The bounding sphere.
    pub(super) centre: [f32; 3],
    pub(super) radius: f32,
}

/// Splits the mesh into runs of [`CHUNK`] vertices (whole triangles) and bounds each.
pub(super) fn chunks(mesh: &[Vertex]) -> Vec<Chunk> {
    mesh.chunks(CHUNK)
        .enumerate()
        .map(|(k, run)| {
            let n = run.len() as f32;
            let centre = [0, 1, 2].map(|i| run.iter().map(|v| v.position[i]).sum::<f32>() / n);
            let radius = run
                .iter()
                .map(|v| {
                    (0..3)
                        .map(|i| (v.position[i] - centre[i]).powi(2))
                        .sum::<f32>()
                        .sqrt()
                })
                .fold(0.0, f32::max);
            Chunk {
                first: (k * CHUNK) as u32,
                count: run.len() as u32,
                centre,
                radius,
            }
        })
        .collect()
}
