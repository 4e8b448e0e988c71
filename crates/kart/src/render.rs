//! Offscreen rendering with wgpu, headless: a 3D chase view from behind the kart (the road
//! with alternating kerbs, stars, floating blocks beside the track), read back as RGBA, and the
//! paper's features: the frame averaged down to 25x19 and converted to CIELAB.
//!
//! It runs on any adapter wgpu finds, Mesa's CPU rasterisers included (llvmpipe through EGL,
//! lavapipe through Vulkan); with none it says what to install.

use std::collections::HashMap;

use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

use crate::lab::srgb8_to_lab;
use crate::sim::Kart;
use crate::track::Track;

/// The paper's frame.
pub const FRAME: (u32, u32) = (800, 600);
/// The features' grid: 25 x 19 cells, 3 LAB numbers each.
pub const GRID: (u32, u32) = (25, 19);
pub const FEATURES: usize = (GRID.0 * GRID.1 * 3) as usize;
/// The features are averaged from a frame of 4 x 4 pixels a cell (100 x 76), with the same
/// camera: the 800x600 frame's 32 x 31.6-pixel boxes give the same averages up to aliasing, at
/// a sixtieth of the fill (the prototype of the design notes did the same).
pub const FEATURE_FRAME: (u32, u32) = (GRID.0 * 4, GRID.1 * 4);

/// Where the camera sits: metres behind and above the kart, pitch down and horizontal field of
/// view in degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub back: f32,
    pub up: f32,
    pub pitch_deg: f32,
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

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(
        "no graphics adapter found ({0}). Install Mesa's software rasterisers: on Debian \
         `apt-get install libegl-mesa0 libgl1-mesa-dri` (OpenGL through EGL) or \
         `apt-get install mesa-vulkan-drivers libvulkan1` (Vulkan, lavapipe)"
    )]
    NoAdapter(String),
    #[error("the graphics device could not be opened: {0}")]
    Device(String),
    #[error("reading the frame back failed: {0}")]
    Readback(String),
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Vertex {
    position: [f32; 3],
    colour: [f32; 3],
}

const SHADER: &str = r#"
struct Uniforms { view_proj: mat4x4<f32> };
@group(0) @binding(0) var<uniform> u: Uniforms;
struct Out { @builtin(position) position: vec4<f32>, @location(0) colour: vec3<f32> };
@vertex fn vs(@location(0) p: vec3<f32>, @location(1) c: vec3<f32>) -> Out {
    var o: Out;
    o.position = u.view_proj * vec4<f32>(p, 1.0);
    o.colour = c;
    return o;
}
@fragment fn fs(i: Out) -> @location(0) vec4<f32> { return vec4<f32>(i.colour, 1.0); }
"#;

/// A colour target, its depth buffer and the buffer it is read back through.
struct Target {
    colour: wgpu::Texture,
    view: wgpu::TextureView,
    depth: wgpu::TextureView,
    readback: wgpu::Buffer,
    padded_row: u32,
}

/// A renderer for one track.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    pipeline: wgpu::RenderPipeline,
    vertices: wgpu::Buffer,
    chunks: Vec<Chunk>,
    uniforms: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    targets: HashMap<(u32, u32), Target>,
    background: [u8; 3],
    pub camera: Camera,
    /// Which adapter renders (for reports).
    pub adapter: String,
}

const COLOUR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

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
fn scene(track: &Track) -> Vec<Vertex> {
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
    let mut seed = 0x5eed_u64 ^ n as u64;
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

/// Vertices per culling chunk: 48 road segments (96 m), or 400 star or block triangles.
const CHUNK: usize = 48 * 18;

/// A run of the vertex buffer with the sphere that bounds it.
#[derive(Clone, Copy, Debug)]
struct Chunk {
    first: u32,
    count: u32,
    centre: [f32; 3],
    radius: f32,
}

/// Splits the mesh into runs of [`CHUNK`] vertices (whole triangles) and bounds each.
fn chunks(mesh: &[Vertex]) -> Vec<Chunk> {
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

/// Whether a sphere is at least partly inside the frustum of a view-projection matrix.
fn visible(m: &Mat4, centre: [f32; 3], radius: f32) -> bool {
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

/// Column-major 4x4 matrices, as WGSL reads them.
type Mat4 = [[f32; 4]; 4];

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

impl Renderer {
    /// Opens the first adapter wgpu finds and uploads `track`'s scene.
    pub fn new(track: &Track) -> Result<Renderer, RenderError> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle());
        let adapter =
            pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
                .map_err(|e| RenderError::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        let adapter_name = format!("{} ({:?})", info.name, info.backend);
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("kart"),
            required_limits:
                wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| RenderError::Device(e.to_string()))?;
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("kart"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let layout_entry = wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let bind_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: None,
            entries: &[layout_entry],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: None,
            bind_group_layouts: &[Some(&bind_layout)],
            immediate_size: 0,
        });
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("kart"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<Vertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attributes,
                })],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: COLOUR_FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let mesh = scene(track);
        let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("scene"),
            contents: bytemuck::cast_slice(&mesh),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("camera"),
            size: 64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &bind_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniforms.as_entire_binding(),
            }],
        });
        Ok(Renderer {
            device,
            queue,
            pipeline,
            vertices,
            chunks: chunks(&mesh),
            uniforms,
            bind_group,
            targets: HashMap::new(),
            background: track.colours.space,
            camera: Camera::default(),
            adapter: adapter_name,
        })
    }

    fn target(&mut self, size: (u32, u32)) -> &Target {
        let device = &self.device;
        self.targets.entry(size).or_insert_with(|| {
            let extent = wgpu::Extent3d {
                width: size.0,
                height: size.1,
                depth_or_array_layers: 1,
            };
            let texture = |format, usage| {
                device.create_texture(&wgpu::TextureDescriptor {
                    label: None,
                    size: extent,
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage,
                    view_formats: &[],
                })
            };
            let colour = texture(
                COLOUR_FORMAT,
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            );
            let depth = texture(DEPTH_FORMAT, wgpu::TextureUsages::RENDER_ATTACHMENT)
                .create_view(&Default::default());
            // Rows copied to a buffer are padded to 256 bytes.
            let padded_row = (size.0 * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
                * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
            let readback = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("readback"),
                size: u64::from(padded_row * size.1),
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let view = colour.create_view(&Default::default());
            Target {
                colour,
                view,
                depth,
                readback,
                padded_row,
            }
        })
    }

    /// Renders the chase view of `kart` at `size` and returns its RGBA pixels, row by row from
    /// the top.
    pub fn render(
        &mut self,
        track: &Track,
        kart: &Kart,
        size: (u32, u32),
    ) -> Result<Vec<u8>, RenderError> {
        let matrix = view_projection(&self.camera, track, kart, size.0 as f32 / size.1 as f32);
        self.queue
            .write_buffer(&self.uniforms, 0, bytemuck::cast_slice(&matrix));
        let background = self.background.map(|v| f64::from(v) / 255.0);
        self.target(size);
        let target = &self.targets[&size];
        let mut encoder = self.device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: None,
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &target.view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: background[0],
                            g: background[1],
                            b: background[2],
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &target.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.bind_group, &[]);
            pass.set_vertex_buffer(0, self.vertices.slice(..));
            // Only the pieces of the scene in view: the rasteriser is on the CPU.
            for c in self
                .chunks
                .iter()
                .filter(|c| visible(&matrix, c.centre, c.radius))
            {
                pass.draw(c.first..c.first + c.count, 0..1);
            }
        }
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &target.colour,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &target.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(target.padded_row),
                    rows_per_image: Some(size.1),
                },
            },
            wgpu::Extent3d {
                width: size.0,
                height: size.1,
                depth_or_array_layers: 1,
            },
        );
        self.queue.submit([encoder.finish()]);
        let (sender, receiver) = std::sync::mpsc::channel();
        target
            .readback
            .map_async(wgpu::MapMode::Read, .., move |r| {
                let _ = sender.send(r);
            });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        receiver
            .recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let mut pixels = Vec::with_capacity((size.0 * size.1 * 4) as usize);
        {
            let mapped = target
                .readback
                .get_mapped_range(..)
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            for row in 0..size.1 as usize {
                let start = row * target.padded_row as usize;
                pixels.extend_from_slice(&mapped[start..start + (size.0 * 4) as usize]);
            }
        }
        target.readback.unmap();
        Ok(pixels)
    }

    /// The paper's features of the view from `kart`: 25 x 19 cells averaged from the frame,
    /// each as CIELAB `[L, a, b]`, row by row from the top (1,425 numbers).
    pub fn features(&mut self, track: &Track, kart: &Kart) -> Result<Vec<f32>, RenderError> {
        let (w, h) = FEATURE_FRAME;
        let pixels = self.render(track, kart, FEATURE_FRAME)?;
        Ok(average_to_lab(&pixels, w, h))
    }
}

/// Averages an RGBA frame (`w` x `h`, a multiple of the grid) into the 25 x 19 grid and
/// converts each cell to CIELAB.
pub fn average_to_lab(pixels: &[u8], w: u32, h: u32) -> Vec<f32> {
    let (gw, gh) = GRID;
    let (bw, bh) = (w / gw, h / gh);
    let mut out = Vec::with_capacity(FEATURES);
    for gy in 0..gh {
        for gx in 0..gw {
            let mut sum = [0u32; 3];
            for y in gy * bh..(gy + 1) * bh {
                for x in gx * bw..(gx + 1) * bw {
                    let p = ((y * w + x) * 4) as usize;
                    for c in 0..3 {
                        sum[c] += u32::from(pixels[p + c]);
                    }
                }
            }
            let count = bw * bh;
            let mean = sum.map(|s| ((s + count / 2) / count) as u8);
            out.extend_from_slice(&srgb8_to_lab(mean));
        }
    }
    out
}

/// Writes RGBA pixels as a PNG file.
pub fn write_png(path: &std::path::Path, pixels: &[u8], w: u32, h: u32) -> std::io::Result<()> {
    let file = std::io::BufWriter::new(std::fs::File::create(path)?);
    let mut encoder = png::Encoder::new(file, w, h);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(std::io::Error::other)?;
    writer
        .write_image_data(pixels)
        .map_err(std::io::Error::other)
}
