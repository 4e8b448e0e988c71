//! The chase camera: where it sits behind the kart, its view-projection matrix, and the
//! frustum test that culls scene chunks.

use glam::{Mat4, Vec3};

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

/// The camera's view-projection matrix for `kart` on `track` (z up, depth 0..1, column-major
/// as WGSL reads it).
pub fn view_projection(camera: &Camera, track: &Track, kart: &Kart, aspect: f32) -> Mat4 {
    let s = &track.samples()[kart.sample];
    let (h, pitch) = (kart.heading as f32, camera.pitch_deg.to_radians());
    let forward = Vec3::new(h.cos() * pitch.cos(), h.sin() * pitch.cos(), -pitch.sin());
    let eye = Vec3::new(
        kart.x as f32 - camera.back * h.cos(),
        kart.y as f32 - camera.back * h.sin(),
        s.z as f32 + camera.up,
    );
    let view = glam::camera::rh::view::look_to_mat4(eye, forward, Vec3::Z);
    // The field of view is horizontal: the vertical one follows from the aspect ratio.
    let half_height = (camera.fov_deg.to_radians() / 2.0).tan() / aspect;
    // wgpu's clip space: depth 0..1, y up, as Direct3D's.
    let projection = glam::camera::rh::proj::directx::perspective(
        2.0 * half_height.atan(),
        aspect,
        0.1,
        2_000.0,
    );
    projection * view
}

/// Whether a sphere is at least partly inside the frustum of a view-projection matrix.
pub(super) fn visible(m: &Mat4, centre: Vec3, radius: f32) -> bool {
    // The clip-space planes (Gribb and Hartmann) of a depth-0..1 projection.
    let (r0, r1, r2, r3) = (m.row(0), m.row(1), m.row(2), m.row(3));
    let planes = [r3 + r0, r3 - r0, r3 + r1, r3 - r1, r2, r3 - r2];
    planes
        .iter()
        .all(|p| p.truncate().dot(centre) + p.w >= -radius * p.truncate().length())
}
