//! Scenes: a tree plus camera, lights, background, materials and march settings — and the Rhai
//! scene language that builds them from untrusted scripts.

#[cfg(feature = "script")]
mod builtin;
#[cfg(feature = "script")]
mod script;
mod settings;
#[cfg(feature = "script")]
mod vocabulary;

#[cfg(feature = "script")]
pub use builtin::{BUILTIN_SCENES, builtin_source};
#[cfg(feature = "script")]
pub use script::{
    SceneScript, ScriptError, ScriptLimits, load_scene, load_script, registered_words, run_script, scene_source,
};
pub use settings::{SettingValue, Settings};
#[cfg(feature = "script")]
pub use vocabulary::{Receiver, WORDS, Word, suggestion};

use crate::camera::Camera;
use crate::march::MarchSettings;
use crate::sdf::{Material, Sdf};
use crate::shade::{Light, Lighting, NormalSettings};
use glam::DVec3;

/// Everything needed to render a picture.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The shape.
    pub sdf: Sdf,
    /// The camera.
    pub camera: Camera,
    /// Lights, ambient, shadows, occlusion.
    pub lighting: Lighting,
    /// Colour of rays that miss.
    pub background: DVec3,
    /// Sphere-tracing settings.
    pub march: MarchSettings,
    /// How shading takes normals.
    pub normals: NormalSettings,
    /// Material of surfaces that set none.
    pub default_material: Material,
    /// Whether a script replaced the default lights (its first `.light` does).
    pub(crate) lights_set: bool,
    /// What the script did that is allowed but probably not meant (a field of view below 5°, a
    /// colour component above 1), one line each, for the caller to show.
    pub warnings: Vec<String>,
}

impl Scene {
    /// A scene around `sdf` with octomarch's defaults: the article's two lights and ambient 0.5,
    /// a camera framing the shape's bounds from the (8, 5, 7) direction, a black background.
    pub fn new(sdf: Sdf) -> Scene {
        let b = sdf.bounds();
        let (target, radius) = if b.is_finite() && !b.is_empty() {
            (b.center(), b.half_extents().length().max(1e-3))
        } else {
            (DVec3::ZERO, 1.5)
        };
        let fov: f64 = 30.0;
        let dist = (radius / (fov.to_radians() * 0.5).sin()) * 1.1;
        let eye = target + DVec3::new(8.0, 5.0, 7.0).normalize() * dist;
        Scene {
            sdf,
            camera: Camera::look_at(eye, target, fov),
            lighting: Lighting {
                ambient: DVec3::splat(0.5),
                lights: article_lights(0.0),
                shadows: None,
                ao: None,
                fog: None,
            },
            background: DVec3::ZERO,
            march: MarchSettings::default(),
            normals: NormalSettings::default(),
            default_material: Material::default(),
            lights_set: false,
            warnings: Vec::new(),
        }
    }
}

impl Scene {
    /// The march and normal settings together (what `.march(#{ … })` sets).
    pub fn settings(&self) -> Settings {
        Settings { march: self.march, normals: self.normals }
    }
    /// Replaces the march and normal settings.
    pub fn set_settings(&mut self, s: Settings) {
        (self.march, self.normals) = (s.march, s.normals);
    }
}

/// The article's two lights at time `t`, intensity 0.4 each.
pub fn article_lights(t: f64) -> Vec<Light> {
    vec![
        Light { pos: DVec3::new(4.0 * t.sin(), 2.0, 4.0 * t.cos()), intensity: DVec3::splat(0.4) },
        Light { pos: DVec3::new(2.0 * (0.37 * t).sin(), 2.0 * (0.37 * t).cos(), 2.0), intensity: DVec3::splat(0.4) },
    ]
}
