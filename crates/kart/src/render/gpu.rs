//! The GPU plumbing: the adapter and device, the pipeline, the scene's buffers, render targets
//! by size and their read-back.

use std::collections::HashMap;

use wgpu::util::DeviceExt;

use super::camera::{view_projection, visible, Camera};
use super::features::average_to_lab;
use super::scene::{chunks, scene, Chunk, Vertex};
use super::{RenderError, FEATURE_FRAME};
use crate::sim::Kart;
use crate::track::Track;

/// A colour target, its depth buffer and the buffer it is read back through.
struct Target {
    colour: wgpu::Texture,
    view: wgpu::TextureView,
    depth: wgpu::TextureView,
    readback: wgpu::Buffer,
    padded_row: u32,
}

/// One frame of a batch: its camera's uniform buffer and bind group, and its target.
struct Slot {
    uniforms: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    target: Target,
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
    bind_layout: wgpu::BindGroupLayout,
    targets: HashMap<(u32, u32), Target>,
    /// For frames rendered together: each its own camera and feature-sized target.
    slots: Vec<Slot>,
    background: [u8; 3],
    /// Where the camera sits.
    pub camera: Camera,
    /// Which adapter renders (for reports).
    pub adapter: String,
}

/// Most vertices in one draw call: adjacent visible chunks are drawn together up to this.
/// Mesa's draw module resets every vertex of a draw each time its vertex buffer fills, so a
/// long draw costs more than its length; 432 (three chunks) gave a third more feature frames a
/// second on star than unbounded runs, and the same pixels (the same triangles, in order).
const DRAW_VERTICES: usize = 432;

const COLOUR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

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
        let shader = device.create_shader_module(wgpu::include_wgsl!("shader.wgsl"));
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
        let (uniforms, bind_group) = camera_binding(&device, &bind_layout);
        Ok(Renderer {
            device,
            queue,
            pipeline,
            vertices,
            chunks: chunks(&mesh),
            uniforms,
            bind_group,
            bind_layout,
            targets: HashMap::new(),
            slots: Vec::new(),
            background: track.colours.space,
            camera: Camera::default(),
            adapter: adapter_name,
        })
    }

    fn target(&mut self, size: (u32, u32)) -> &Target {
        let device = &self.device;
        self.targets
            .entry(size)
            .or_insert_with(|| new_target(device, size))
    }

    /// A camera slot for the batch: its uniform buffer and bind group, and a target.
    fn new_slot(&self) -> Slot {
        let (uniforms, bind_group) = camera_binding(&self.device, &self.bind_layout);
        Slot {
            uniforms,
            bind_group,
            target: new_target(&self.device, FEATURE_FRAME),
        }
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
        self.queue.write_buffer(
            &self.uniforms,
            0,
            bytemuck::cast_slice(&matrix.to_cols_array()),
        );
        self.target(size);
        let target = &self.targets[&size];
        let mut encoder = self.device.create_command_encoder(&Default::default());
        self.encode(&mut encoder, target, &self.bind_group, &matrix, size);
        self.queue.submit([encoder.finish()]);
        let mut frames = self.read_back(&[target], size)?;
        Ok(frames.pop().expect("one frame"))
    }

    /// The features of the views from each of `karts`, as [`Renderer::features`] gives them
    /// one by one, rendered in one submission and read back together (the round trip to the
    /// device is shared).
    pub fn features_many(
        &mut self,
        track: &Track,
        karts: &[Kart],
    ) -> Result<Vec<Vec<f32>>, RenderError> {
        let size = FEATURE_FRAME;
        while self.slots.len() < karts.len() {
            let slot = self.new_slot();
            self.slots.push(slot);
        }
        let mut encoder = self.device.create_command_encoder(&Default::default());
        for (kart, slot) in karts.iter().zip(&self.slots) {
            let matrix = view_projection(&self.camera, track, kart, size.0 as f32 / size.1 as f32);
            self.queue.write_buffer(
                &slot.uniforms,
                0,
                bytemuck::cast_slice(&matrix.to_cols_array()),
            );
            self.encode(&mut encoder, &slot.target, &slot.bind_group, &matrix, size);
        }
        self.queue.submit([encoder.finish()]);
        let targets: Vec<&Target> = self.slots[..karts.len()]
            .iter()
            .map(|s| &s.target)
            .collect();
        Ok(self
            .read_back(&targets, size)?
            .iter()
            .map(|pixels| average_to_lab(pixels, size.0, size.1))
            .collect())
    }

    /// Records the pass that draws the view `matrix` into `target`, and its copy to the
    /// target's read-back buffer.
    fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &Target,
        bind_group: &wgpu::BindGroup,
        matrix: &glam::Mat4,
        size: (u32, u32),
    ) {
        let background = self.background.map(|v| f64::from(v) / 255.0);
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
            pass.set_bind_group(0, bind_group, &[]);
            pass.set_vertex_buffer(0, self.vertices.slice(..));
            // Only the pieces of the scene in view: the rasteriser is on the CPU. Neighbouring
            // pieces go in one draw (the same triangles in the same order, fewer calls).
            let mut run: Option<std::ops::Range<u32>> = None;
            for c in self
                .chunks
                .iter()
                .filter(|c| visible(matrix, glam::Vec3::from_array(c.centre), c.radius))
            {
                let piece = c.first..c.first + c.count;
                run = match run {
                    Some(r) if r.end == piece.start && r.len() + piece.len() <= DRAW_VERTICES => {
                        Some(r.start..piece.end)
                    }
                    Some(r) => {
                        pass.draw(r, 0..1);
                        Some(piece)
                    }
                    None => Some(piece),
                };
            }
            if let Some(r) = run {
                pass.draw(r, 0..1);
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
    }

    /// Waits for the submitted work and reads back each of `targets` (of `size`) as RGBA rows
    /// from the top.
    fn read_back(
        &self,
        targets: &[&Target],
        size: (u32, u32),
    ) -> Result<Vec<Vec<u8>>, RenderError> {
        let readback = |e: &dyn std::fmt::Display| RenderError::Readback(e.to_string());
        let (sender, receiver) = std::sync::mpsc::channel();
        for target in targets {
            let sender = sender.clone();
            target
                .readback
                .map_async(wgpu::MapMode::Read, .., move |r| {
                    let _ = sender.send(r);
                });
        }
        drop(sender);
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| readback(&e))?;
        for _ in targets {
            receiver
                .recv()
                .map_err(|e| readback(&e))?
                .map_err(|e| readback(&e))?;
        }
        let mut frames = Vec::with_capacity(targets.len());
        for target in targets {
            let mut pixels = Vec::with_capacity((size.0 * size.1 * 4) as usize);
            {
                let mapped = target
                    .readback
                    .get_mapped_range(..)
                    .map_err(|e| readback(&e))?;
                for row in 0..size.1 as usize {
                    let start = row * target.padded_row as usize;
                    pixels.extend_from_slice(&mapped[start..start + (size.0 * 4) as usize]);
                }
            }
            target.readback.unmap();
            frames.push(pixels);
        }
        Ok(frames)
    }

    /// The paper's features of the view from `kart`: 25 x 19 cells averaged from the frame,
    /// each as CIELAB `[L, a, b]`, row by row from the top (1,425 numbers).
    pub fn features(&mut self, track: &Track, kart: &Kart) -> Result<Vec<f32>, RenderError> {
        let (w, h) = FEATURE_FRAME;
        let pixels = self.render(track, kart, FEATURE_FRAME)?;
        Ok(average_to_lab(&pixels, w, h))
    }
}

/// A colour target of `size` with its depth buffer and read-back buffer.
fn new_target(device: &wgpu::Device, size: (u32, u32)) -> Target {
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
}

/// A camera's uniform buffer (its view-projection matrix) and the bind group that binds it.
fn camera_binding(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
) -> (wgpu::Buffer, wgpu::BindGroup) {
    let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("camera"),
        size: 64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: uniforms.as_entire_binding(),
        }],
    });
    (uniforms, bind_group)
}
