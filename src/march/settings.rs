//! The sphere tracer's settings (the scene language names them in `Settings`'s table).

use std::fmt;

/// How the hit threshold ε is measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EpsilonMode {
    /// ε in scene units (the article's).
    Absolute,
    /// ε as a fraction of the pixel footprint at the ray's distance (a cone of constant angle).
    Pixel,
}

/// What a ray still marching at the step cap becomes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepCap {
    /// A miss (the article's).
    Miss,
    /// A hit at the best point seen (smallest d/t) if its distance is within
    /// [`CAP_HIT_FACTOR`](super::CAP_HIT_FACTOR) hit thresholds of the surface, else a miss.
    Best,
}

/// Settings of the sphere tracer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarchSettings {
    /// Step cap per ray.
    pub max_steps: u32,
    /// Hit threshold (see `epsilon_mode`).
    pub epsilon: f64,
    /// Units of `epsilon`.
    pub epsilon_mode: EpsilonMode,
    /// Start distance along each ray.
    pub min_dist: f64,
    /// Rays reaching this distance miss.
    pub max_dist: f64,
    /// Over-relaxation factor in [1, 2). Above 1, where steps read the slope
    /// ([`MarchParams::slopes`](super::MarchParams::slopes)), it turns on steps sized by how fast
    /// the distance falls ([`OMEGA_MARGIN`](super::OMEGA_MARGIN)), a ray's first step being not
    /// over-relaxed; elsewhere (trees that twist or bend) it is the fixed factor.
    pub omega: f64,
    /// What a ray still marching at the step cap becomes.
    pub step_cap: StepCap,
    /// Hits are crossings, points inside the solid, found by probes past the surface (see
    /// [`PROBE`](super::PROBE)); each is placed one sphere step on from the point whose distance
    /// decided it, onto the surface. Off: the article's hit test, `d < ε`.
    pub refine: bool,
    /// Start every ray where the cone of its 8×8-pixel sub-tile stopped (not in the article).
    pub cone: bool,
    /// Clip rays to the scene's bounding box: rays that miss it cost nothing (not in the article,
    /// which marches every pixel from `min_dist`).
    pub bounds: bool,
}

impl MarchSettings {
    /// The article's settings: 255 steps, ε = 1e-4 absolute, [0, 100].
    pub const ARTICLE: MarchSettings = MarchSettings {
        max_steps: 255,
        epsilon: 1e-4,
        epsilon_mode: EpsilonMode::Absolute,
        min_dist: 0.0,
        max_dist: 100.0,
        omega: 1.0,
        step_cap: StepCap::Miss,
        refine: false,
        cone: false,
        bounds: false,
    };

    /// The two terms of ε(t) = abs + rel·t for a pixel of the given angular size.
    pub fn epsilon_terms(&self, pixel_angle: f64) -> (f64, f64) {
        match self.epsilon_mode {
            EpsilonMode::Absolute => (self.epsilon, 0.0),
            EpsilonMode::Pixel => (0.0, self.epsilon * pixel_angle),
        }
    }

    /// How far outside a surface a hit may be accepted (the largest ε(t) over the range, for a
    /// pixel no wider than π): what the scene's bounds are widened by before rays are clipped.
    pub fn bounds_slack(&self) -> f64 {
        let (abs, rel) = self.epsilon_terms(std::f64::consts::PI);
        abs + rel * self.max_dist + 1e-6
    }

    /// The grazing-check period ([`GRAZING_CHECK`](super::GRAZING_CHECK) steps with
    /// [`StepCap::Best`] and a longer cap; 0 = none).
    pub fn grazing_check(&self) -> u32 {
        if self.step_cap == StepCap::Best && self.max_steps > super::GRAZING_CHECK { super::GRAZING_CHECK } else { 0 }
    }

    /// Checks every field; the message names the field and the value.
    pub fn validate(&self) -> Result<(), SettingsError> {
        let bad =
            |field: &'static str, value: f64, expected: &'static str| Err(SettingsError { field, value, expected });
        if self.max_steps == 0 || self.max_steps > 100_000 {
            return bad("max_steps", self.max_steps as f64, "an integer in 1..=100000");
        }
        if !(self.epsilon.is_finite() && self.epsilon > 0.0 && self.epsilon <= 1e3) {
            return bad("epsilon", self.epsilon, "a positive number up to 1000");
        }
        if !(self.min_dist.is_finite() && self.min_dist >= 0.0) {
            return bad("min_dist", self.min_dist, "a non-negative finite number");
        }
        if !(self.max_dist.is_finite() && self.max_dist > self.min_dist && self.max_dist <= 1e9) {
            return bad("max_dist", self.max_dist, "a finite number above min_dist, at most 1e9");
        }
        if !(self.omega >= 1.0 && self.omega < 2.0) {
            return bad("omega", self.omega, "a number in [1, 2)");
        }
        Ok(())
    }
}

impl Default for MarchSettings {
    /// octomarch's defaults, picked on the front that `octomarch pareto part6` measured (README):
    /// ε = 0.003 of the pixel footprint, ω = 1.2 with the fallback, 60 000 steps (the reference's
    /// own final cap) keeping the best candidate (rays still marching checked every 512 steps for
    /// a grazed surface), hits confirmed as crossings and refined, bounds clipping and the cone
    /// pre-pass.
    fn default() -> Self {
        MarchSettings {
            max_steps: 60_000,
            epsilon: 0.003,
            epsilon_mode: EpsilonMode::Pixel,
            min_dist: 0.0,
            max_dist: 100.0,
            omega: 1.2,
            step_cap: StepCap::Best,
            refine: true,
            cone: true,
            bounds: true,
        }
    }
}

/// A march setting out of range.
#[derive(Clone, Debug, PartialEq)]
pub struct SettingsError {
    /// Field name.
    pub field: &'static str,
    /// The value given.
    pub value: f64,
    /// What it must be.
    pub expected: &'static str,
}

impl fmt::Display for SettingsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} must be {}, got {}", self.field, self.expected, self.value)
    }
}

impl std::error::Error for SettingsError {}
