//! The GPU backend: a scene's compute shader ([`compute_shader`]) run through wgpu. Pipelines are
//! cached by the shader's source, which holds the tree's structure but none of its numbers, so an
//! animated scene compiles once and then only uploads its parameter buffer each frame.

use crate::render::{ColorOrder, Frame, Outputs, RenderOptions, View, grey_by_depth};
use crate::scene::Scene;
use crate::sdf::Sdf;
use crate::shader::{ComputeShader, compute_shader, eval_shader};
use std::collections::HashMap;
use std::sync::{Mutex, MutexGuard, OnceLock, PoisonError};
use std::time::Instant;
use wgpu::util::DeviceExt;

/// Why the GPU backend cannot render: no adapter, a failed device request, a shader the driver
/// refused, or a frame larger than the device's buffers.
#[derive(Clone, Debug, PartialEq)]
pub struct GpuError(pub String);

impl std::fmt::Display for GpuError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for GpuError {}

/// How long a GPU frame took.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GpuTimes {
    /// Upload, dispatch and wait, with the pixels copied into the read-back buffer on the device
    /// but not mapped or copied out (milliseconds).
    pub dispatch_ms: f64,
    /// The same with the read-back into the frame (milliseconds).
    pub total_ms: f64,
    /// Whether this frame compiled a new pipeline (its time is in neither figure).
    pub compiled: bool,
}

/// A wgpu device with the pipelines compiled so far.
pub struct Gpu {
    device: wgpu::Device,
    queue: wgpu::Queue,
    adapter: String,
    pipelines: HashMap<String, wgpu::ComputePipeline>,
    buffers: Option<Buffers>,
}

/// The storage buffers of one frame size.
struct Buffers {
    pixels: u64,
    params: Option<(usize, wgpu::Buffer)>,
    colour: wgpu::Buffer,
    depth: wgpu::Buffer,
    steps: wgpu::Buffer,
    readback: wgpu::Buffer,
}

/// A triangle covering the viewport, for image shaders.
const FULL_SCREEN: &str = "@vertex\nfn main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {\n    let x = f32(i & 1u) * 4.0 - 1.0;\n    let y = f32(i >> 1u) * 4.0 - 1.0;\n    return vec4<f32>(x, y, 0.0, 1.0);\n}\n";

/// Pipelines kept before the cache starts afresh.
const MAX_PIPELINES: usize = 64;

/// Pixels in a compute workgroup's side (`entry.wgsl`'s `@workgroup_size(8, 8)`).
const GROUP: u32 = 8;

impl Gpu {
    /// Opens the first adapter wgpu finds (Vulkan, Metal or DX12; `WGPU_BACKEND` overrides). On
    /// a machine without a GPU, Mesa's lavapipe (`mesa-vulkan-drivers`) is such an adapter.
    pub fn new() -> Result<Gpu, GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        if std::env::var_os("WGPU_BACKEND").is_none() {
            desc.backends = wgpu::Backends::PRIMARY;
        }
        let instance = wgpu::Instance::new(desc);
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
            .map_err(|e| {
                GpuError(format!(
                    "no GPU adapter found ({e}); install a Vulkan driver (on a machine without a GPU: Mesa's lavapipe, Debian package mesa-vulkan-drivers)"
                ))
            })?;
        let info = adapter.get_info();
        let limits = wgpu::Limits {
            max_storage_buffer_binding_size: adapter.limits().max_storage_buffer_binding_size,
            max_buffer_size: adapter.limits().max_buffer_size,
            ..wgpu::Limits::default()
        };
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("octomarch"),
            required_limits: limits,
            ..Default::default()
        }))
        .map_err(|e| GpuError(format!("the GPU adapter {} refused a device: {e}", info.name)))?;
        let kind = match info.device_type {
            wgpu::DeviceType::Cpu => ", a CPU rasteriser",
            _ => "",
        };
        let adapter = format!("{} ({:?}{kind})", info.name, info.backend);
        Ok(Gpu { device, queue, adapter, pipelines: HashMap::new(), buffers: None })
    }

    /// The adapter's name, backend and kind.
    pub fn adapter(&self) -> &str {
        &self.adapter
    }

    /// Pipelines compiled so far (one per structure of tree, settings and view).
    pub fn pipelines_compiled(&self) -> usize {
        self.pipelines.len()
    }

    /// Renders `scene` into `frame` (resized to `opts`; depth and steps filled when asked or
    /// when the view needs them), and says how long it took.
    pub fn render_into(
        &mut self,
        scene: &Scene,
        opts: &RenderOptions,
        frame: &mut Frame,
    ) -> Result<GpuTimes, GpuError> {
        self.run(scene, opts, Some(frame))
    }

    /// Renders `scene` without reading the pixels back: what a frame shown on the GPU costs.
    pub fn render_without_readback(&mut self, scene: &Scene, opts: &RenderOptions) -> Result<GpuTimes, GpuError> {
        self.run(scene, opts, None)
    }

    fn run(&mut self, scene: &Scene, opts: &RenderOptions, frame: Option<&mut Frame>) -> Result<GpuTimes, GpuError> {
        let (w, h) = (opts.width, opts.height);
        let shader = compute_shader(scene, opts.view, w, h).map_err(|e| GpuError(e.0))?;
        let compiled = self.ensure_pipeline(&shader)?;
        let start = Instant::now();
        let pixels = w as u64 * h as u64;
        self.ensure_buffers(pixels, &shader.params)?;
        let pipeline = &self.pipelines[&shader.source];
        let Some(b) = self.buffers.as_ref() else { unreachable!("ensure_buffers made them") };
        let Some((_, params)) = b.params.as_ref() else { unreachable!("ensure_buffers made them") };
        self.queue.write_buffer(params, 0, bytemuck::cast_slice(&shader.params));
        let mut enc = self.encode_dispatch(
            pipeline,
            &[params, &b.colour, &b.depth, &b.steps],
            (w.div_ceil(GROUP), h.div_ceil(GROUP)),
        );
        let Some(frame) = frame else {
            self.queue.submit([enc.finish()]);
            self.wait()?;
            let ms = start.elapsed().as_secs_f64() * 1e3;
            return Ok(GpuTimes { dispatch_ms: ms, total_ms: ms, compiled });
        };
        // Depth and steps always come back: the frame's statistics (hits, steps a ray) need them;
        // the frame keeps them where asked (or where the depth view needs them).
        let outputs = Outputs { depth: opts.outputs.depth || opts.view == View::Depth, steps: opts.outputs.steps };
        let bytes = pixels * 4;
        enc.copy_buffer_to_buffer(&b.colour, 0, &b.readback, 0, bytes);
        enc.copy_buffer_to_buffer(&b.depth, 0, &b.readback, bytes, bytes);
        enc.copy_buffer_to_buffer(&b.steps, 0, &b.readback, 2 * bytes, bytes);
        self.queue.submit([enc.finish()]);
        self.wait()?;
        let dispatch_ms = start.elapsed().as_secs_f64() * 1e3;
        let slice = b.readback.slice(..);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        self.wait()?;
        frame.resize(w, h, outputs);
        frame.stats = Default::default();
        frame.stats.rays = pixels;
        {
            let view = slice.get_mapped_range().map_err(|e| GpuError(format!("reading the frame back: {e}")))?;
            let n = pixels as usize;
            frame.rgba.copy_from_slice(&view[..4 * n]);
            let depth: &[f32] = bytemuck::cast_slice(&view[4 * n..8 * n]);
            let steps: &[u32] = bytemuck::cast_slice(&view[8 * n..12 * n]);
            frame.stats.hits = depth.iter().filter(|d| d.is_finite()).count() as u64;
            frame.stats.steps = steps.iter().map(|&s| s as u64).sum();
            frame.stats.depth_range = crate::render::depth_range(depth);
            if outputs.depth {
                frame.depth.copy_from_slice(depth);
            }
            for (s, &v) in frame.steps.iter_mut().zip(steps) {
                *s = v.min(u16::MAX as u32) as u16;
            }
        }
        b.readback.unmap();
        // The shader writes RGBA.
        frame.order = ColorOrder::Rgba;
        frame.reorder(opts.order);
        if opts.view == View::Depth {
            grey_by_depth(frame);
        }
        let total_ms = start.elapsed().as_secs_f64() * 1e3;
        frame.stats.ms = total_ms;
        Ok(GpuTimes { dispatch_ms, total_ms, compiled })
    }

    /// Distances of `tree` (as given; the renderer simplifies first) at `points`, evaluated by
    /// the generated WGSL: what the GPU evaluator test checks against the f64 oracle.
    pub fn evaluate(&mut self, tree: &Sdf, points: &[[f32; 3]]) -> Result<Vec<f32>, GpuError> {
        if points.is_empty() {
            return Ok(Vec::new());
        }
        let shader = eval_shader(tree).map_err(|e| GpuError(e.0))?;
        self.ensure_pipeline(&shader)?;
        let pipeline = &self.pipelines[&shader.source];
        let init = |label: &str, contents: &[u8], usage: wgpu::BufferUsages| {
            self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage })
        };
        let storage = wgpu::BufferUsages::STORAGE;
        self.check_params(&shader.params)?;
        let params = init("params", bytemuck::cast_slice(&shader.params), wgpu::BufferUsages::UNIFORM);
        let input = init("points", bytemuck::cast_slice(points), storage);
        let bytes = points.len() as u64 * 4;
        let output = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("distances"),
            size: bytes,
            usage: storage | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc =
            self.encode_dispatch(pipeline, &[&params, &input, &output], ((points.len() as u32).div_ceil(64), 1));
        enc.copy_buffer_to_buffer(&output, 0, &readback, 0, bytes);
        self.queue.submit([enc.finish()]);
        let slice = readback.slice(..);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        self.wait()?;
        let view = slice.get_mapped_range().map_err(|e| GpuError(format!("reading distances back: {e}")))?;
        Ok(bytemuck::cast_slice(&view).to_vec())
    }

    /// Whether the driver takes a WGSL module (an exported shader, say).
    pub fn check_wgsl(&self, source: &str) -> Result<(), GpuError> {
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let _module = self.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("checked WGSL"),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        match pollster::block_on(scope.pop()) {
            Some(e) => Err(GpuError(format!("the WGSL was refused: {}", error_chain(&e)))),
            None => Ok(()),
        }
    }

    /// Renders a Shadertoy image shader (`mainImage`, `iResolution`, `iTime`) at `width` ×
    /// `height` and returns its RGBA8 pixels, rows top first: how the tests check that an
    /// exported shader compiles (through naga's GLSL front end) and draws the scene's picture.
    pub fn run_shadertoy(&mut self, glsl: &str, width: u32, height: u32, time: f32) -> Result<Vec<u8>, GpuError> {
        let fragment = format!(
            "#version 450\nlayout(set = 0, binding = 0) uniform Shadertoy {{ vec3 iResolution; float iTime; int iFrame; }};\nlayout(location = 0) out vec4 outColor;\n{glsl}\nvoid main() {{\n    vec4 c = vec4(0.0);\n    // Shadertoy's fragCoord counts rows from the bottom, Vulkan's from the top.\n    mainImage(c, vec2(gl_FragCoord.x, iResolution.y - gl_FragCoord.y));\n    outColor = c;\n}}\n"
        );
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let vs = self.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("full-screen triangle"),
            source: wgpu::ShaderSource::Wgsl(FULL_SCREEN.into()),
        });
        let fs = self.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("shadertoy image"),
            source: wgpu::ShaderSource::Glsl {
                shader: fragment.into(),
                stage: wgpu::naga::ShaderStage::Fragment,
                defines: &[],
            },
        });
        let format = wgpu::TextureFormat::Rgba8Unorm;
        let pipeline = self.device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("shadertoy"),
            layout: None,
            vertex: wgpu::VertexState {
                module: &vs,
                entry_point: Some("main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: Default::default(),
            depth_stencil: None,
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &fs,
                entry_point: Some("main"),
                compilation_options: Default::default(),
                targets: &[Some(format.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError(format!("the GLSL shader was refused: {}", error_chain(&e))));
        }
        let uniforms: [f32; 8] = [width as f32, height as f32, 1.0, time, 0.0, 0.0, 0.0, 0.0];
        let uniform = self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("shadertoy uniforms"),
            contents: bytemuck::cast_slice(&uniforms),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &pipeline.get_bind_group_layout(0),
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() }],
        });
        let size = wgpu::Extent3d { width, height, depth_or_array_layers: 1 };
        let texture = self.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("shadertoy target"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let row = (width * 4).div_ceil(256) * 256;
        let readback = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("shadertoy readback"),
            size: row as u64 * height as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let target = texture.create_view(&Default::default());
        let mut enc = self.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: None,
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                ..Default::default()
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &group, &[]);
            pass.draw(0..3, 0..1);
        }
        enc.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &readback,
                layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(row), rows_per_image: None },
            },
            size,
        );
        self.queue.submit([enc.finish()]);
        let slice = readback.slice(..);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        self.wait()?;
        let view = slice.get_mapped_range().map_err(|e| GpuError(format!("reading the image back: {e}")))?;
        Ok(view.chunks(row as usize).flat_map(|r| &r[..width as usize * 4]).copied().collect())
    }

    /// A command encoder holding one compute pass of `pipeline` over `groups` workgroups, its
    /// group 0 bound to `buffers` in binding order.
    fn encode_dispatch(
        &self,
        pipeline: &wgpu::ComputePipeline,
        buffers: &[&wgpu::Buffer],
        groups: (u32, u32),
    ) -> wgpu::CommandEncoder {
        let entries: Vec<wgpu::BindGroupEntry> = buffers
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry { binding: i as u32, resource: b.as_entire_binding() })
            .collect();
        let group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &pipeline.get_bind_group_layout(0),
            entries: &entries,
        });
        let mut enc = self.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &group, &[]);
            pass.dispatch_workgroups(groups.0, groups.1, 1);
        }
        enc
    }

    fn wait(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| GpuError(format!("waiting for the GPU: {e}")))
    }

    /// Compiles the shader's pipeline unless one with the same source exists; returns whether it
    /// compiled.
    fn ensure_pipeline(&mut self, shader: &ComputeShader) -> Result<bool, GpuError> {
        if self.pipelines.contains_key(&shader.source) {
            return Ok(false);
        }
        // A window whose script is edited keeps making new structures: keep the cache bounded.
        if self.pipelines.len() >= MAX_PIPELINES {
            self.pipelines.clear();
        }
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = self.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("octomarch scene"),
            source: wgpu::ShaderSource::Wgsl(shader.source.as_str().into()),
        });
        let pipeline = self.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("octomarch frame"),
            layout: None,
            module: &module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(GpuError(format!("the GPU driver refused the scene's shader: {}", error_chain(&e))));
        }
        self.pipelines.insert(shader.source.clone(), pipeline);
        Ok(true)
    }

    /// Whether the numbers fit the device's uniform buffers (64 KiB, 16 384 numbers, at least).
    fn check_params(&self, params: &[f32]) -> Result<(), GpuError> {
        let limit = self.device.limits().max_uniform_buffer_binding_size as usize;
        if params.len() * 4 > limit {
            return Err(GpuError(format!(
                "the scene has {} numbers; this GPU's uniform buffers hold {}",
                params.len(),
                limit / 4
            )));
        }
        Ok(())
    }

    fn ensure_buffers(&mut self, pixels: u64, params: &[f32]) -> Result<(), GpuError> {
        self.check_params(params)?;
        let limit = self.device.limits().max_storage_buffer_binding_size;
        if pixels * 4 > limit {
            return Err(GpuError(format!(
                "a frame of {pixels} pixels needs {} MiB buffers; this GPU binds at most {} MiB",
                (pixels * 4) >> 20,
                limit >> 20
            )));
        }
        let storage = |label: &str| {
            self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: pixels * 4,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            })
        };
        if self.buffers.as_ref().is_none_or(|b| b.pixels != pixels) {
            self.buffers = Some(Buffers {
                pixels,
                params: None,
                colour: storage("colour"),
                depth: storage("depth"),
                steps: storage("steps"),
                readback: self.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("readback"),
                    size: pixels * 12,
                    usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                }),
            });
        }
        let Some(b) = self.buffers.as_mut() else { unreachable!("made above") };
        if b.params.as_ref().is_none_or(|(n, _)| *n != params.len()) {
            let buffer = self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("params"),
                contents: bytemuck::cast_slice(params),
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            });
            b.params = Some((params.len(), buffer));
        }
        Ok(())
    }
}

/// A wgpu error's report (with its causes and the source excerpt) on one line.
fn error_chain(e: &dyn std::error::Error) -> String {
    e.to_string().split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The process's GPU, opened on first use (the error too is kept: there is no adapter to retry).
pub fn shared_gpu() -> Result<MutexGuard<'static, Gpu>, GpuError> {
    static GPU: OnceLock<Result<Mutex<Gpu>, GpuError>> = OnceLock::new();
    match GPU.get_or_init(|| Gpu::new().map(Mutex::new)) {
        Ok(gpu) => Ok(gpu.lock().unwrap_or_else(PoisonError::into_inner)),
        Err(e) => Err(e.clone()),
    }
}
