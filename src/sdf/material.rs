//! Surface materials: what the shader does where a ray hits.

use super::error::{non_negative, non_negative3};
use super::{Node, Sdf, SdfError};
use glam::DVec3;

/// A colour or intensity argument: a `DVec3`, an `[f64; 3]`, or one number for all three channels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rgb(pub DVec3);

impl From<f64> for Rgb {
    fn from(v: f64) -> Self {
        Rgb(DVec3::splat(v))
    }
}
impl From<DVec3> for Rgb {
    fn from(v: DVec3) -> Self {
        Rgb(v)
    }
}
impl From<[f64; 3]> for Rgb {
    fn from(v: [f64; 3]) -> Self {
        Rgb(DVec3::from(v))
    }
}

/// A surface material.
#[derive(Clone, Debug, PartialEq)]
pub enum Material {
    /// Flat colour, no lighting (the article's Part 1).
    Unlit(DVec3),
    /// The article's Phong model: ambient `ka`, diffuse `kd`, specular `ks`, exponent `shininess`.
    Phong {
        /// Ambient reflectance, per channel.
        ka: DVec3,
        /// Diffuse reflectance (the surface's colour), per channel.
        kd: DVec3,
        /// Specular reflectance, per channel.
        ks: DVec3,
        /// Specular exponent.
        shininess: f64,
    },
    /// Phong with `ka = kd = (N + 1) / 2` (the article's Part 6).
    NormalPhong {
        /// Specular reflectance, per channel.
        ks: DVec3,
        /// Specular exponent.
        shininess: f64,
    },
}

impl Material {
    /// The article's Parts 2–5 material.
    pub fn article() -> Material {
        Material::Phong { ka: DVec3::splat(0.2), kd: DVec3::new(0.7, 0.2, 0.2), ks: DVec3::ONE, shininess: 10.0 }
    }
    /// Flat colour.
    pub fn unlit(rgb: impl Into<Rgb>) -> Result<Material, SdfError> {
        Ok(Material::Unlit(non_negative3("unlit", "colour", rgb.into().0)?))
    }
    /// Phong material.
    pub fn phong(
        ka: impl Into<Rgb>,
        kd: impl Into<Rgb>,
        ks: impl Into<Rgb>,
        shininess: f64,
    ) -> Result<Material, SdfError> {
        Ok(Material::Phong {
            ka: non_negative3("phong", "ka", ka.into().0)?,
            kd: non_negative3("phong", "kd", kd.into().0)?,
            ks: non_negative3("phong", "ks", ks.into().0)?,
            shininess: non_negative("phong", "shininess", shininess)?,
        })
    }
    /// Normal-coloured Phong material.
    pub fn normal_phong(ks: impl Into<Rgb>, shininess: f64) -> Result<Material, SdfError> {
        Ok(Material::NormalPhong {
            ks: non_negative3("normal_phong", "ks", ks.into().0)?,
            shininess: non_negative("normal_phong", "shininess", shininess)?,
        })
    }
    /// Whether shading needs the surface normal.
    pub fn needs_normal(&self) -> bool {
        !matches!(self, Material::Unlit(_))
    }
}

impl Default for Material {
    fn default() -> Self {
        Material::NormalPhong { ks: DVec3::splat(0.6), shininess: 16.0 }
    }
}

impl Sdf {
    /// Gives everything below this node the material `m` (the innermost material wins).
    pub fn material(&self, m: Material) -> Sdf {
        Sdf::new(Node::Material { child: self.clone(), material: m })
    }
}
