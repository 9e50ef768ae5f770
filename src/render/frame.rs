//! The rendered frame: 8-bit colour (RGBA, or BGRA for a window), depth and per-pixel step
//! counts, with statistics.

use std::path::Path;

/// What the colour buffer shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// Shaded colour.
    Color,
    /// Distance along the ray, white near, black at max distance.
    Depth,
    /// Step count as a heat map (black 0, red, yellow, white at the step cap).
    Steps,
    /// Normals mapped to colour, `(N + 1) / 2`.
    Normals,
    /// Soft-shadow visibility, grey: each hit point's mean over the lights (white fully lit,
    /// black hidden from every light or facing away); misses show the background.
    Shadows,
}

impl View {
    /// Parses the CLI name.
    pub fn parse(s: &str) -> Option<View> {
        Some(match s {
            "color" | "colour" => View::Color,
            "depth" => View::Depth,
            "steps" => View::Steps,
            "normals" => View::Normals,
            "shadows" => View::Shadows,
            _ => return None,
        })
    }
}

/// Which buffers a render writes besides colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Outputs {
    /// Hit distance per pixel ([`Frame::depth`]).
    pub depth: bool,
    /// Marching steps per pixel ([`Frame::steps`]).
    pub steps: bool,
}

impl Outputs {
    /// Colour only: what a picture or a window needs.
    pub const COLOR: Outputs = Outputs { depth: false, steps: false };
    /// Colour, depth and steps: what accuracy work needs.
    pub const ALL: Outputs = Outputs { depth: true, steps: true };
}

/// The byte order of a frame's colour pixels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ColorOrder {
    /// Red, green, blue, alpha: what PNG files and most image libraries take.
    #[default]
    Rgba,
    /// Blue, green, red, alpha: each pixel a little-endian `0xAARRGGBB` word, what X11 and
    /// Windows windows (and so minifb's buffers) show without a conversion pass.
    Bgra,
}

impl ColorOrder {
    /// The pixel of colour bytes `[r, g, b]` (alpha 255) as a little-endian word in this order.
    #[inline]
    pub fn pixel(self, [r, g, b]: [u8; 3]) -> u32 {
        match self {
            ColorOrder::Rgba => u32::from_le_bytes([r, g, b, 255]),
            ColorOrder::Bgra => u32::from_le_bytes([b, g, r, 255]),
        }
    }
}

/// The phases of a render that [`Stats::phase_ms`] times.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Tile culling against the scene bounds, choosing the pruned tree, generating and clipping rays.
    Setup = 0,
    /// The cone pre-pass.
    Cone,
    /// Sphere tracing, hand-backs and hit refinement.
    March,
    /// Normals at the hits.
    Normals,
    /// Materials, lights, shadows and occlusion.
    Shading,
    /// Writing pixels: colour bytes, depth, steps, and the background fill of culled blocks.
    Stores,
}

impl Phase {
    /// Every phase, in order.
    pub const ALL: [Phase; 6] =
        [Phase::Setup, Phase::Cone, Phase::March, Phase::Normals, Phase::Shading, Phase::Stores];
    /// The name `bench --json` uses.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Setup => "setup",
            Phase::Cone => "cone",
            Phase::March => "march",
            Phase::Normals => "normals",
            Phase::Shading => "shading",
            Phase::Stores => "stores",
        }
    }
}

/// Counters of one render.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    /// Pixels rendered (culled ones included).
    pub rays: u64,
    /// Rays that hit a surface.
    pub hits: u64,
    /// Marching steps summed over rays.
    pub steps: u64,
    /// Points at which the SDF was evaluated, lanes of a packet each counted (marching, normals,
    /// materials, shadows, occlusion).
    pub sdf_evals: u64,
    /// Lane slots of marching steps (packet steps × lanes): `steps / lane_slots` is utilisation.
    pub lane_slots: u64,
    /// Pixels whose colour came out NaN (written as the background).
    pub nan_pixels: u64,
    /// Rays that ran out of steps.
    pub exhausted: u64,
    /// Tree nodes evaluated by marching steps, each lane counted: over `lane_slots` it is the
    /// nodes a step evaluates after per-tile pruning.
    pub node_evals: u64,
    /// Pixels filled with the background without generating a ray (their block of pixels cannot
    /// see the scene's bounds).
    pub culled: u64,
    /// Time spent in each [`Phase`] summed over threads, milliseconds (only with
    /// [`RenderOptions::phases`](super::RenderOptions::phases)).
    pub phase_ms: [f64; 6],
    /// Nearest and farthest hit in the frame (the depth view's grey ramp spans it); `None`
    /// without hits or when the frame kept no depth.
    pub depth_range: Option<(f32, f32)>,
    /// Wall time of the render, milliseconds.
    pub ms: f64,
}

impl Stats {
    /// Adds another band's counters.
    pub fn add(&mut self, o: &Stats) {
        self.rays += o.rays;
        self.hits += o.hits;
        self.steps += o.steps;
        self.sdf_evals += o.sdf_evals;
        self.lane_slots += o.lane_slots;
        self.nan_pixels += o.nan_pixels;
        self.exhausted += o.exhausted;
        self.node_evals += o.node_evals;
        self.culled += o.culled;
        self.depth_range = match (self.depth_range, o.depth_range) {
            (Some(a), Some(b)) => Some((a.0.min(b.0), a.1.max(b.1))),
            (a, b) => a.or(b),
        };
        for (a, b) in self.phase_ms.iter_mut().zip(o.phase_ms) {
            *a += b;
        }
    }
    /// Nodes a marching step evaluates per lane, on average (after per-tile pruning).
    pub fn nodes_per_step(&self) -> f64 {
        if self.lane_slots == 0 { 0.0 } else { self.node_evals as f64 / self.lane_slots as f64 }
    }
    /// Distance evaluations per pixel (marching, normals, materials, shadows, occlusion).
    pub fn evals_per_pixel(&self) -> f64 {
        if self.rays == 0 { 0.0 } else { self.sdf_evals as f64 / self.rays as f64 }
    }
    /// Fraction of marching lane slots that did useful work.
    pub fn lane_utilization(&self) -> f64 {
        if self.lane_slots == 0 { 1.0 } else { self.steps as f64 / self.lane_slots as f64 }
    }
    /// Mean steps per ray.
    pub fn steps_per_ray(&self) -> f64 {
        if self.rays == 0 { 0.0 } else { self.steps as f64 / self.rays as f64 }
    }
}

/// A rendered image with its depth and step buffers.
#[derive(Clone, Debug, Default)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Colour, 4 bytes a pixel in the frame's [`order`](Frame::order), row-major from the top row.
    pub rgba: Vec<u8>,
    /// The byte order of [`rgba`](Frame::rgba)'s pixels: the one the render was asked for
    /// ([`RenderOptions::order`](super::RenderOptions::order)).
    pub order: ColorOrder,
    /// Hit distance per pixel (`f32::INFINITY` where the ray missed); empty unless the render
    /// asked for it ([`Outputs::depth`]).
    pub depth: Vec<f32>,
    /// Steps per pixel; empty unless the render asked for them ([`Outputs::steps`]).
    pub steps: Vec<u16>,
    /// Counters of the render that filled it.
    pub stats: Stats,
}

impl Frame {
    /// A black frame with every buffer.
    pub fn new(width: u32, height: u32) -> Frame {
        let mut f = Frame::default();
        f.resize(width, height, Outputs::ALL);
        f
    }
    /// Resizes the buffers (keeping their allocations when they shrink or stay); buffers not in
    /// `outputs` become empty.
    pub fn resize(&mut self, width: u32, height: u32, outputs: Outputs) {
        let n = width as usize * height as usize;
        self.width = width;
        self.height = height;
        self.rgba.resize(n * 4, 0);
        self.depth.resize(if outputs.depth { n } else { 0 }, f32::INFINITY);
        self.steps.resize(if outputs.steps { n } else { 0 }, 0);
    }
    /// Whether pixel `i` was hit (needs the depth buffer: false without it).
    pub fn is_hit(&self, i: usize) -> bool {
        self.depth.get(i).is_some_and(|d| d.is_finite())
    }
    /// Puts the colour pixels in `order`, swapping red and blue in place where the frame holds
    /// the other one.
    pub fn reorder(&mut self, order: ColorOrder) {
        if order != self.order {
            for px in self.rgba.chunks_exact_mut(4) {
                px.swap(0, 2);
            }
            self.order = order;
        }
    }
    /// Pixel `i`'s red, green and blue bytes, whatever the frame's order.
    #[inline]
    pub fn rgb(&self, i: usize) -> [u8; 3] {
        let p = &self.rgba[4 * i..4 * i + 3];
        match self.order {
            ColorOrder::Rgba => [p[0], p[1], p[2]],
            ColorOrder::Bgra => [p[2], p[1], p[0]],
        }
    }
    /// The colour pixels as RGBA bytes: borrowed, or converted where the frame is BGRA.
    fn rgba_bytes(&self) -> std::borrow::Cow<'_, [u8]> {
        match self.order {
            ColorOrder::Rgba => std::borrow::Cow::Borrowed(&self.rgba),
            ColorOrder::Bgra => {
                std::borrow::Cow::Owned(self.rgba.chunks_exact(4).flat_map(|p| [p[2], p[1], p[0], p[3]]).collect())
            }
        }
    }
    /// Encodes the colour buffer as a PNG into `w`.
    pub fn write_png<W: std::io::Write + std::io::Seek>(&self, w: &mut W) -> Result<(), image::ImageError> {
        image::write_buffer_with_format(
            w,
            &self.rgba_bytes(),
            self.width,
            self.height,
            image::ExtendedColorType::Rgba8,
            image::ImageFormat::Png,
        )
    }
    /// Writes the colour buffer as a PNG.
    pub fn save_png(&self, path: &Path) -> Result<(), image::ImageError> {
        image::save_buffer_with_format(
            path,
            &self.rgba_bytes(),
            self.width,
            self.height,
            image::ExtendedColorType::Rgba8,
            image::ImageFormat::Png,
        )
    }
}

/// Colour byte from a value in [0, 1]: clamp, then round to nearest.
#[inline]
pub(crate) fn to_byte(v: f64) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// Heat-map colour for a fraction in [0, 1]: black → red → yellow → white.
#[inline]
pub(crate) fn heat<T: crate::lanes::Real>(x: T) -> crate::lanes::V3<T> {
    let (zero, one) = (T::zero(), T::one());
    let x = x.clamp(zero, one) * T::splat(3.0);
    crate::lanes::V3::new(x.min(one), (x - one).clamp(zero, one), (x - T::splat(2.0)).clamp(zero, one))
}
