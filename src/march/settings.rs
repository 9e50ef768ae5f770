//! March settings: the scene language's `.march(#{ … })` map.

use std::fmt;

/// How the hit threshold ε is measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EpsilonMode {
    /// ε in scene units (the article's).
    Absolute,
    /// ε as a fraction of the pixel footprint at the ray's distance (a cone of constant angle).
    Pixel,
}

/// How normals are estimated from the gradient.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalMode {
    /// Central differences, 6 evaluations (the article's).
    Central,
    /// Tetrahedral differences, 4 evaluations.
    Tetra,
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
    /// Over-relaxation factor in [1, 2).
    pub omega: f64,
    /// Normal estimator.
    pub normals: NormalMode,
    /// Finite-difference step for normals.
    pub normal_epsilon: f64,
    /// What a ray still marching at the step cap becomes.
    pub step_cap: StepCap,
    /// One more sphere-tracing step after each hit (moves hits onto the surface).
    pub refine: bool,
    /// Start every ray where the cone of its 8×8-pixel sub-tile stopped (not in the article).
    pub cone: bool,
    /// Clip rays to the scene's bounding box: rays that miss it cost nothing (not in the article,
    /// which marches every pixel from `min_dist`).
    pub bounds: bool,
}

impl MarchSettings {
    /// The article's settings: 255 steps, ε = 1e-4 absolute, [0, 100], central normals.
    pub const ARTICLE: MarchSettings = MarchSettings {
        max_steps: 255,
        epsilon: 1e-4,
        epsilon_mode: EpsilonMode::Absolute,
        min_dist: 0.0,
        max_dist: 100.0,
        omega: 1.0,
        normals: NormalMode::Central,
        normal_epsilon: 1e-4,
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
        if !(self.normal_epsilon.is_finite() && self.normal_epsilon > 0.0 && self.normal_epsilon <= 1.0) {
            return bad("normal_epsilon", self.normal_epsilon, "a positive number up to 1");
        }
        Ok(())
    }
}

/// One setting's value as the scene language writes it.
#[derive(Clone, Debug, PartialEq)]
pub enum SettingValue {
    /// A number (`max_steps`, `epsilon`, …).
    Number(f64),
    /// A name (`epsilon_mode`, `normals`, `step_cap`).
    Text(String),
    /// A switch (`refine`, `cone`, `bounds`).
    Flag(bool),
}

impl fmt::Display for SettingValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SettingValue::Number(n) => write!(f, "{n}"),
            SettingValue::Text(t) => write!(f, "\"{t}\""),
            SettingValue::Flag(b) => write!(f, "{b}"),
        }
    }
}

/// The names of an enum setting's values, and the values.
const EPSILON_MODES: [(&str, EpsilonMode); 2] = [("absolute", EpsilonMode::Absolute), ("pixel", EpsilonMode::Pixel)];
const NORMAL_MODES: [(&str, NormalMode); 2] = [("central", NormalMode::Central), ("tetra", NormalMode::Tetra)];
const STEP_CAPS: [(&str, StepCap); 2] = [("miss", StepCap::Miss), ("best", StepCap::Best)];

/// The name of `v` in `table`.
fn name_of<E: PartialEq + Copy>(table: &[(&'static str, E)], v: E) -> &'static str {
    table.iter().find(|(_, e)| *e == v).map_or("?", |(n, _)| n)
}

/// The value named `v` in `table`, or the message naming the choices.
fn parse_name<E: Copy>(table: &[(&'static str, E)], key: &str, v: &SettingValue) -> Result<E, String> {
    let choices = table.iter().map(|(n, _)| format!("\"{n}\"")).collect::<Vec<_>>().join(" or ");
    match v {
        SettingValue::Text(t) => table
            .iter()
            .find(|(n, _)| n == t)
            .map(|(_, e)| *e)
            .ok_or_else(|| format!("{key} must be {choices}, got \"{t}\"")),
        other => Err(format!("{key} must be {choices}, got {other}")),
    }
}

impl MarchSettings {
    /// Every setting's name, as the scene language's `.march(#{ … })` spells it: the one place
    /// the names are written (parsing, printing and the Pareto sweep's records use it).
    pub const KEYS: [&'static str; 12] = [
        "max_steps",
        "epsilon",
        "epsilon_mode",
        "min_dist",
        "max_dist",
        "omega",
        "normals",
        "normal_epsilon",
        "step_cap",
        "refine",
        "cone",
        "bounds",
    ];

    /// The value of setting `key` (one of [`KEYS`](Self::KEYS)).
    pub fn get(&self, key: &str) -> Option<SettingValue> {
        use SettingValue::{Flag, Number, Text};
        Some(match key {
            "max_steps" => Number(self.max_steps as f64),
            "epsilon" => Number(self.epsilon),
            "epsilon_mode" => Text(name_of(&EPSILON_MODES, self.epsilon_mode).to_string()),
            "min_dist" => Number(self.min_dist),
            "max_dist" => Number(self.max_dist),
            "omega" => Number(self.omega),
            "normals" => Text(name_of(&NORMAL_MODES, self.normals).to_string()),
            "normal_epsilon" => Number(self.normal_epsilon),
            "step_cap" => Text(name_of(&STEP_CAPS, self.step_cap).to_string()),
            "refine" => Flag(self.refine),
            "cone" => Flag(self.cone),
            "bounds" => Flag(self.bounds),
            _ => return None,
        })
    }

    /// Sets `key` to `v`, checking only the value's kind; ranges are [`validate`](Self::validate)'s,
    /// once every key is set. The message names the setting and what it takes.
    pub fn set(&mut self, key: &str, v: &SettingValue) -> Result<(), String> {
        let number = || match v {
            SettingValue::Number(n) => Ok(*n),
            other => Err(format!("{key} must be a number, got {other}")),
        };
        let flag = || match v {
            SettingValue::Flag(b) => Ok(*b),
            other => Err(format!("{key} must be true or false, got {other}")),
        };
        match key {
            "max_steps" => {
                let n = number()?;
                // The range is validate's; here only what fits a step count.
                if !(n.fract() == 0.0 && (0.0..=u32::MAX as f64).contains(&n)) {
                    return Err(format!("max_steps must be an integer in 1..=100000, got {n}"));
                }
                self.max_steps = n as u32;
            }
            "epsilon" => self.epsilon = number()?,
            "epsilon_mode" => self.epsilon_mode = parse_name(&EPSILON_MODES, key, v)?,
            "min_dist" => self.min_dist = number()?,
            "max_dist" => self.max_dist = number()?,
            "omega" => self.omega = number()?,
            "normals" => self.normals = parse_name(&NORMAL_MODES, key, v)?,
            "normal_epsilon" => self.normal_epsilon = number()?,
            "step_cap" => self.step_cap = parse_name(&STEP_CAPS, key, v)?,
            "refine" => self.refine = flag()?,
            "cone" => self.cone = flag()?,
            "bounds" => self.bounds = flag()?,
            other => return Err(format!("unknown setting '{other}' (known: {})", Self::KEYS.join(", "))),
        }
        Ok(())
    }
}

impl Default for MarchSettings {
    /// octomarch's defaults, picked on the front that `octomarch pareto part6` measured (README):
    /// ε = 0.003 of the pixel footprint, ω = 1.2 with the fallback, 512 steps keeping the best
    /// candidate, one refinement step, tetrahedral normals, bounds clipping and the cone pre-pass.
    fn default() -> Self {
        MarchSettings {
            max_steps: 512,
            epsilon: 0.003,
            epsilon_mode: EpsilonMode::Pixel,
            min_dist: 0.0,
            max_dist: 100.0,
            omega: 1.2,
            normals: NormalMode::Tetra,
            normal_epsilon: 1e-4,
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
        write!(f, "march: {} must be {}, got {}", self.field, self.expected, self.value)
    }
}

impl std::error::Error for SettingsError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_setting_reads_back_what_was_set() {
        let (mut s, other) = (MarchSettings::default(), MarchSettings::ARTICLE);
        for key in MarchSettings::KEYS {
            let v = other.get(key).unwrap_or_else(|| panic!("{key} has no value"));
            s.set(key, &v).unwrap_or_else(|e| panic!("{key}: {e}"));
        }
        assert_eq!(s, other, "setting every key from the article's settings gives the article's settings");
    }

    #[test]
    fn wrong_kinds_and_names_are_refused_by_name() {
        let mut s = MarchSettings::default();
        let cases = [
            ("max_steps", SettingValue::Number(2.5), "max_steps must be an integer"),
            ("epsilon", SettingValue::Text("small".into()), "epsilon must be a number"),
            ("normals", SettingValue::Text("sobel".into()), "normals must be \"central\" or \"tetra\", got \"sobel\""),
            ("cone", SettingValue::Number(1.0), "cone must be true or false"),
            ("speed", SettingValue::Number(1.0), "unknown setting 'speed' (known: max_steps, epsilon"),
        ];
        for (key, v, says) in cases {
            let e = s.set(key, &v).expect_err(key);
            assert!(e.contains(says), "{key}: {e}");
        }
    }
}
