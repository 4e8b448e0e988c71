//! The chase camera: where it sits behind the kart, its view-projection matrix, and the
//! frustum test that culls scene chunks.

use crate::sim::Kart;
use crate::track::Track;

/// Where the camera sits: metres behind and above the kart, pitch down and horizontal field of
/// view in degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Metres behind the kart.
    pub back: f32,
    /// Metres above the road.
    pub up: f32,
    /// Pitch down, in degrees.
    pub pitch_deg: f32,
    /// Horizontal field of view, in degrees.
    pub fov_deg: f32,
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            back: 4.0,
            up: 2.5,
            pitch_deg: 12.0,
            fov_deg: 70.0,
        }
    }
}

/// Column-major 4x4 matrices, as WGSL reads them.
pub type Mat4 = [[f32; 4]; 4];

fn mul(a: &Mat4, b: &Mat4) -> Mat4 {
    let mut m = [[0.0; 4]; 4];
    for (c, column) in m.iter_mut().enumerate() {
        for (r, value) in column.iter_mut().enumerate() {
            *value = (0..4).map(|k| a[k][r] * b[c][k]).sum();
        }
    }
    m
}

/// The camera's view-projection matrix for `kart` on `track` (z up, depth 0..1).
pub fn view_projection(camera: &Camera, track: &Track, kart: &Kart, aspect: f32) -> Mat4 {
    let s = &track.samples()[kart.sample];
    let (h, pitch) = (kart.heading as f32, camera.pitch_deg.to_radians());
    let forward = [h.cos() * pitch.cos(), h.sin() * pitch.cos(), -pitch.sin()];
    let eye = [
        kart.x as f32 - camera.back * h.cos(),
        kart.y as f32 - camera.back * h.sin(),
        s.z as f32 + camera.up,
    ];
    let normalise = |v: [f32; 3]| {
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        v.map(|x| x / l)
    };
    let cross = |a: [f32; 3], b: [f32; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let dot = |a: [f32; 3], b: [f32; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let f = normalise(forward);
    let r = normalise(cross(f, [0.0, 0.0, 1.0]));
    let u = cross(r, f);
    let view: Mat4 = [
        [r[0], u[0], -f[0], 0.0],
        [r[1], u[1], -f[1], 0.0],
        [r[2], u[2], -f[2], 0.0],
        [-dot(r, eye), -dot(u, eye), dot(f, eye), 1.0],
    ];
    let (near, far) = (0.1f32, 2_000.0f32);
    let half_width = (camera.fov_deg.to_radians() / 2.0).tan();
    let half_height = half_width / aspect;
    let proj: Mat4 = [
        [1.0 / half_width, 0.0, 0.0, 0.0],
        [0.0, 1.0 / half_height, 0.0, 0.0],
        [0.0, 0.0, far / (near - far), -1.0],
        [0.0, 0.0, near * far / (near - far), 0.0],
    ];
    mul(&proj, &view)
}

/// Whether a sphere is at least partly inside the frustum of a view-projection matrix.
pub(super) fn visible(m: &Mat4, centre: [f32; 3], radius: f32) -> bool {
    // The clip-space planes (Gribb and Hartmann) of a depth-0..1 projection.
    let row = |r: usize| [m[0][r], m[1][r], m[2][r], m[3][r]];
    let (r0, r1, r2, r3) = (row(0), row(1), row(2), row(3));
    let planes = [
        [r3[0] + r0[0], r3[1] + r0[1], r3[2] + r0[2], r3[3] + r0[3]],
        [r3[0] - r0[0], r3[1] - r0[1], r3[2] - r0[2], r3[3] - r0[3]],
        [r3[0] + r1[0], r3[1] + r1[1], r3[2] + r1[2], r3[3] + r1[3]],
        [r3[0] - r1[0], r3[1] - r1[1], r3[2] - r1[2], r3[3] - r1[3]],
        r2,
        [r3[0] - r2[0], r3[1] - r2[1], r3[2] - r2[2], r3[3] - r2[3]],
    ];
    planes.iter().all(|p| {
        let norm = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        p[0] * centre[0] + p[1] * centre[1] + p[2] * centre[2] + p[3] >= -radius * norm
    })
}
