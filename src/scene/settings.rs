//! The scene language's `.march(#{ … })` map: every setting of marching and of normals, named
//! once. Parsing, printing and the Pareto sweep's records all go through [`Settings::KEYS`].

use crate::march::{EpsilonMode, MarchSettings, SettingsError, StepCap};
use crate::shade::{NormalMode, NormalSettings};
use std::fmt;

/// The settings a scene's `.march(#{ … })` map sets: the sphere tracer's and the normals'.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Settings {
    /// How rays are marched.
    pub march: MarchSettings,
    /// How shading takes normals.
    pub normals: NormalSettings,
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

impl Settings {
    /// The article's settings: its march loop and its `estimateNormal`.
    pub const ARTICLE: Settings = Settings { march: MarchSettings::ARTICLE, normals: NormalSettings::ARTICLE };

    /// Every setting's name, as the scene language's `.march(#{ … })` spells it: the one place
    /// the names are written.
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
        let (m, n) = (&self.march, &self.normals);
        Some(match key {
            "max_steps" => Number(m.max_steps as f64),
            "epsilon" => Number(m.epsilon),
            "epsilon_mode" => Text(name_of(&EPSILON_MODES, m.epsilon_mode).to_string()),
            "min_dist" => Number(m.min_dist),
            "max_dist" => Number(m.max_dist),
            "omega" => Number(m.omega),
            "normals" => Text(name_of(&NORMAL_MODES, n.mode).to_string()),
            "normal_epsilon" => Number(n.epsilon),
            "step_cap" => Text(name_of(&STEP_CAPS, m.step_cap).to_string()),
            "refine" => Flag(m.refine),
            "cone" => Flag(m.cone),
            "bounds" => Flag(m.bounds),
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
        let (m, n) = (&mut self.march, &mut self.normals);
        match key {
            "max_steps" => {
                let steps = number()?;
                // The range is validate's; here only what fits a step count.
                if !(steps.fract() == 0.0 && (0.0..=u32::MAX as f64).contains(&steps)) {
                    return Err(format!("max_steps must be an integer in 1..=100000, got {steps}"));
                }
                m.max_steps = steps as u32;
            }
            "epsilon" => m.epsilon = number()?,
            "epsilon_mode" => m.epsilon_mode = parse_name(&EPSILON_MODES, key, v)?,
            "min_dist" => m.min_dist = number()?,
            "max_dist" => m.max_dist = number()?,
            "omega" => m.omega = number()?,
            "normals" => n.mode = parse_name(&NORMAL_MODES, key, v)?,
            "normal_epsilon" => n.epsilon = number()?,
            "step_cap" => m.step_cap = parse_name(&STEP_CAPS, key, v)?,
            "refine" => m.refine = flag()?,
            "cone" => m.cone = flag()?,
            "bounds" => m.bounds = flag()?,
            other => return Err(format!("unknown setting '{other}' (known: {})", Self::KEYS.join(", "))),
        }
        Ok(())
    }

    /// These settings over the distance range of `m` (the sweep and `--default-march` keep a
    /// scene's own range: it is part of the scene, not of a speed/accuracy trade).
    pub fn with_range_of(self, m: &MarchSettings) -> Settings {
        Settings { march: MarchSettings { min_dist: m.min_dist, max_dist: m.max_dist, ..self.march }, ..self }
    }

    /// Checks every field's range; the message names the field and the value.
    pub fn validate(&self) -> Result<(), SettingsError> {
        self.march.validate()?;
        self.normals.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_setting_reads_back_what_was_set() {
        let (mut s, other) = (Settings::default(), Settings::ARTICLE);
        assert_ne!(s, other);
        for key in Settings::KEYS {
            let v = other.get(key).unwrap_or_else(|| panic!("{key} has no value"));
            s.set(key, &v).unwrap_or_else(|e| panic!("{key}: {e}"));
        }
        assert_eq!(s, other, "setting every key from the article's settings gives the article's settings");
    }

    #[test]
    fn wrong_kinds_names_and_ranges_are_refused_by_name() {
        let mut s = Settings::default();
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
        for (key, bad) in [("normal_epsilon", 0.0), ("omega", 2.0), ("max_dist", f64::NAN)] {
            let mut s = Settings::default();
            s.set(key, &SettingValue::Number(bad)).expect(key);
            let e = s.validate().expect_err(key).to_string();
            assert!(e.starts_with(&format!("{key} must be")), "{key}: {e}");
        }
    }
}
