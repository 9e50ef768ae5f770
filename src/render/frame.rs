//! The rendered frame: RGBA8 colour, depth and per-pixel step counts, with statistics.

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
}

impl View {
    /// Parses the CLI name.
    pub fn parse(s: &str) -> Option<View> {
        Some(match s {
            "color" | "colour" => View::Color,
            "depth" => View::Depth,
            "steps" => View::Steps,
            "normals" => View::Normals,
            _ => return None,
        })
    }
}

/// Counters of one render.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    /// Primary rays (pixels).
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
    /// Colour, 4 bytes a pixel, row-major from the top row.
    pub rgba: Vec<u8>,
    /// Hit distance per pixel (`f32::INFINITY` where the ray missed).
    pub depth: Vec<f32>,
    /// Steps per pixel.
    pub steps: Vec<u16>,
    /// Counters of the render that filled it.
    pub stats: Stats,
}

impl Frame {
    /// A black frame.
    pub fn new(width: u32, height: u32) -> Frame {
        let mut f = Frame::default();
        f.resize(width, height);
        f
    }
    /// Resizes the buffers (keeping their allocations when they shrink or stay).
    pub fn resize(&mut self, width: u32, height: u32) {
        let n = width as usize * height as usize;
        self.width = width;
        self.height = height;
        self.rgba.resize(n * 4, 0);
        self.depth.resize(n, f32::INFINITY);
        self.steps.resize(n, 0);
    }
    /// Whether pixel `i` was hit.
    pub fn is_hit(&self, i: usize) -> bool {
        self.depth[i].is_finite()
    }
    /// Encodes the colour buffer as a PNG into `w`.
    pub fn write_png<W: std::io::Write + std::io::Seek>(&self, w: &mut W) -> Result<(), image::ImageError> {
        image::write_buffer_with_format(
            w,
            &self.rgba,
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
            &self.rgba,
            self.width,
            self.height,
            image::ExtendedColorType::Rgba8,
            image::ImageFormat::Png,
        )
    }
}

/// Colour byte from a value in [0, 1]: clamp, then round to nearest (DESIGN §2).
#[inline]
pub(crate) fn to_byte(v: f64) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8
}

/// Heat-map colour for a fraction in [0, 1]: black → red → yellow → white.
pub(crate) fn heat(x: f64) -> [f64; 3] {
    let x = x.clamp(0.0, 1.0) * 3.0;
    [x.min(1.0), (x - 1.0).clamp(0.0, 1.0), (x - 2.0).clamp(0.0, 1.0)]
}
