//! Offscreen rendering with wgpu, headless: a 3D chase view from behind the kart (the road
//! with alternating kerbs, stars, floating blocks beside the track), read back as RGBA, and the
//! paper's features: the frame averaged down to 25x19 and converted to CIELAB.
//!
//! It runs on any adapter wgpu finds, Mesa's CPU rasterisers included (llvmpipe through EGL,
//! lavapipe through Vulkan); with none it says what to install.
//!
//! Its rooms: [`scene`] (the mesh), [`camera`] (the chase view), [`gpu`] (wgpu and read-back),
//! [`features`] (pooling into the paper's features); the shader is `shader.wgsl`.

pub mod camera;
pub mod features;
pub mod gpu;
pub mod scene;

pub use camera::{view_projection, Camera};
pub use features::average_to_lab;
pub use gpu::Renderer;

/// The paper's frame.
pub const FRAME: (u32, u32) = (800, 600);
/// The features' grid: 25 x 19 cells, 3 LAB numbers each.
pub const GRID: (u32, u32) = (25, 19);
/// Numbers in a feature vector: 3 LAB numbers for each grid cell.
pub const FEATURES: usize = (GRID.0 * GRID.1 * 3) as usize;
/// The features are averaged from a frame of 4 x 4 pixels a cell (100 x 76), with the same
/// camera: the 800x600 frame's 32 x 31.6-pixel boxes give the same averages up to aliasing, at
/// a sixtieth of the fill (the prototype of the design notes did the same).
pub const FEATURE_FRAME: (u32, u32) = (GRID.0 * 4, GRID.1 * 4);

#[derive(Debug, thiserror::Error)]
/// Why the renderer could not render.
pub enum RenderError {
    #[error(
        "no graphics adapter found ({0}). Install Mesa's software rasterisers: on Debian \
         `apt-get install libegl-mesa0 libgl1-mesa-dri` (OpenGL through EGL) or \
         `apt-get install mesa-vulkan-drivers libvulkan1` (Vulkan, lavapipe)"
    )]
    /// No adapter: what wgpu said.
    NoAdapter(String),
    #[error("the graphics device could not be opened: {0}")]
    /// The device could not be opened: what wgpu said.
    Device(String),
    #[error("reading the frame back failed: {0}")]
    /// The frame could not be read back: what wgpu said.
    Readback(String),
}
