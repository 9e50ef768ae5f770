//! Rigid motions and scaling. The shape is transformed; evaluation applies the inverse to the point.

use super::error::{finite, finite3, invalid, positive, positive3};
use super::{Node, Sdf, SdfError};
use glam::{DMat3, DVec3};

impl Sdf {
    fn rigid(&self, rot: DMat3, offset: DVec3) -> Sdf {
        Sdf::new(Node::Rigid { child: self.clone(), rot, offset })
    }
    /// Moves the shape by `v`.
    pub fn translate(&self, v: impl Into<DVec3>) -> Result<Sdf, SdfError> {
        let v = finite3("translate", "offset", v.into())?;
        Ok(self.rigid(DMat3::IDENTITY, v))
    }
    /// Rotates the shape by `a` radians about +X (right-handed).
    pub fn rotate_x(&self, a: f64) -> Result<Sdf, SdfError> {
        let a = finite("rotate_x", "angle", a)?;
        Ok(self.rigid(DMat3::from_rotation_x(a), DVec3::ZERO))
    }
    /// Rotates the shape by `a` radians about +Y (glam's `Mat3::from_rotation_y(a)`).
    pub fn rotate_y(&self, a: f64) -> Result<Sdf, SdfError> {
        let a = finite("rotate_y", "angle", a)?;
        Ok(self.rigid(DMat3::from_rotation_y(a), DVec3::ZERO))
    }
    /// Rotates the shape by `a` radians about +Z.
    pub fn rotate_z(&self, a: f64) -> Result<Sdf, SdfError> {
        let a = finite("rotate_z", "angle", a)?;
        Ok(self.rigid(DMat3::from_rotation_z(a), DVec3::ZERO))
    }
    /// Rotates the shape by `a` radians about `axis` (normalised here; must be non-zero).
    pub fn rotate(&self, axis: impl Into<DVec3>, a: f64) -> Result<Sdf, SdfError> {
        let axis = finite3("rotate", "axis", axis.into())?;
        let a = finite("rotate", "angle", a)?;
        let len = axis.length();
        if len.is_nan() || len <= 1e-12 {
            return Err(invalid("rotate", "axis", axis.to_array(), "a non-zero vector"));
        }
        Ok(self.rigid(DMat3::from_axis_angle(axis / len, a), DVec3::ZERO))
    }
    /// Scales the shape uniformly by `s` (distance corrected by `s`, so it stays exact).
    pub fn scale(&self, s: f64) -> Result<Sdf, SdfError> {
        let s = positive("scale", "factor", s)?;
        Ok(Sdf::new(Node::Scale { child: self.clone(), s }))
    }
    /// Scales the shape by `s` per axis (distance corrected by the smallest factor: a bound).
    pub fn scale_xyz(&self, s: impl Into<DVec3>) -> Result<Sdf, SdfError> {
        let s = positive3("scale", "factors", s.into())?;
        if s.x == s.y && s.y == s.z {
            return self.scale(s.x);
        }
        Ok(Sdf::new(Node::ScaleXyz { child: self.clone(), s }))
    }
}
