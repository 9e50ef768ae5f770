//! The article's Phong model, to the letter: no light where L·N < 0, no specular where R·V < 0.

use crate::lanes::{Real, V3};
use crate::sdf::Material;
use glam::DVec3;

/// A point light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Position.
    pub pos: DVec3,
    /// Intensity per channel.
    pub intensity: DVec3,
}

/// Everything lighting needs besides the surface.
#[derive(Clone, Debug, PartialEq)]
pub struct Lighting {
    /// Ambient light (multiplies the material's `ka`).
    pub ambient: DVec3,
    /// Point lights.
    pub lights: Vec<Light>,
    /// Soft-shadow hardness `k` (None: no shadows).
    pub shadows: Option<f64>,
    /// Ambient-occlusion strength (None: none).
    pub ao: Option<f64>,
    /// Distance fog (None: none).
    pub fog: Option<super::Fog>,
}

/// Colour of `material` at hit points `p` with unit normals `n` (or zero), seen along unit
/// directions `view` (from the points towards the eye: the rays' directions reversed), all in
/// the lights' frame; `world_n` is `n` in the world's axes (what a normal-coloured material
/// shows). `shadow(i)` gives the light-`i` visibility per lane and `occlusion` scales the
/// ambient term.
#[inline]
pub fn shade_material<T: Real>(
    material: &Material,
    lighting: &Lighting,
    (p, n, world_n): (V3<T>, V3<T>, V3<T>),
    view: V3<T>,
    occlusion: T,
    mut shadow: impl FnMut(usize, &V3<T>) -> T,
) -> V3<T> {
    let (ka, kd, ks, alpha) = match material {
        Material::Unlit(c) => return V3::splat(*c),
        Material::Phong { ka, kd, ks, shininess } => (V3::splat(*ka), V3::splat(*kd), V3::splat(*ks), *shininess),
        Material::NormalPhong { ks, shininess } => {
            let half = T::splat(0.5);
            let w = world_n;
            let c = V3::new((w.x + T::one()) * half, (w.y + T::one()) * half, (w.z + T::one()) * half);
            (c, c, V3::splat(*ks), *shininess)
        }
    };
    let zero = T::zero();
    let mut colour = V3::<T>::splat(lighting.ambient).mul_elem(ka) * occlusion;
    // Integer shininess (the usual case) by multiplication; any other through ln and exp.
    let int_alpha = (alpha.fract() == 0.0 && (1.0..=1024.0).contains(&alpha)).then_some(alpha as u32);
    let pow = |x: T| match int_alpha {
        Some(n) => x.powi(n),
        None => x.powf(T::splat(alpha)),
    };
    for (i, light) in lighting.lights.iter().enumerate() {
        let l = (V3::<T>::splat(light.pos) - p).normalize_or_zero();
        // R = reflect(−L, N) = −L + 2(N·L)N: unit already (a reflection of a unit vector, or −L
        // where N is zero), so the article's normalize(R) is left out, as is normalize(eye − p):
        // the hit lies on the ray, so that is the ray's direction reversed.
        let dot_ln = l.dot(n);
        let r = n * (T::splat(2.0) * dot_ln) - l;
        let dot_rv = r.dot(view);
        let lit = dot_ln.ge(zero);
        let spec = T::select(lit & dot_rv.ge(zero), pow(dot_rv), zero);
        let diff = T::select(lit, dot_ln, zero);
        let vis = if T::any(lit) { shadow(i, &l) } else { T::one() };
        let term = kd * diff + ks * spec;
        colour = colour + term.mul_elem(V3::splat(light.intensity)) * vis;
    }
    colour
}
