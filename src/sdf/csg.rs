//! Constructive solid geometry: union, intersection, difference and their smooth variants.

use super::error::non_negative;
use super::{Node, Sdf, SdfError};
use crate::lanes::Real;

/// Which smooth blend a [`Node::Smooth`] performs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Blend {
    /// Smooth union (polynomial smooth minimum).
    Union,
    /// Smooth intersection.
    Intersect,
    /// Smooth difference `a − b`.
    Difference,
}

impl Blend {
    /// The scene-language name.
    pub fn name(self) -> &'static str {
        match self {
            Blend::Union => "smooth_union",
            Blend::Intersect => "smooth_intersect",
            Blend::Difference => "smooth_difference",
        }
    }
}

fn push_flat(out: &mut Vec<Sdf>, s: &Sdf, union: bool) {
    match (s.node(), union) {
        (Node::Union(c), true) | (Node::Intersect(c), false) => out.extend(c.iter().cloned()),
        _ => out.push(s.clone()),
    }
}

impl Sdf {
    /// Union of any number of shapes (`min`); nested unions are flattened. `None` if empty.
    pub fn union_all(shapes: &[Sdf]) -> Option<Sdf> {
        let mut v = Vec::new();
        for s in shapes {
            push_flat(&mut v, s, true);
        }
        match v.len() {
            0 => None,
            1 => v.pop(),
            _ => Some(Sdf::new(Node::Union(v))),
        }
    }
    /// Intersection of any number of shapes (`max`); nested intersections are flattened.
    pub fn intersect_all(shapes: &[Sdf]) -> Option<Sdf> {
        let mut v = Vec::new();
        for s in shapes {
            push_flat(&mut v, s, false);
        }
        match v.len() {
            0 => None,
            1 => v.pop(),
            _ => Some(Sdf::new(Node::Intersect(v))),
        }
    }
    /// Union with `other` (`min(a, b)`). Binary here, O(1); [`simplify`](super::simplify)
    /// flattens chains into one n-ary node in a single linear pass.
    pub fn union(&self, other: &Sdf) -> Sdf {
        Sdf::new(Node::Union(vec![self.clone(), other.clone()]))
    }
    /// Intersection with `other` (`max(a, b)`).
    pub fn intersect(&self, other: &Sdf) -> Sdf {
        Sdf::new(Node::Intersect(vec![self.clone(), other.clone()]))
    }
    /// `self` with `other` carved away (`max(a, −b)`).
    pub fn difference(&self, other: &Sdf) -> Sdf {
        Sdf::new(Node::Difference(self.clone(), other.clone()))
    }
    /// Smooth union with blend radius `k` (`k = 0` is the plain union).
    pub fn smooth_union(&self, other: &Sdf, k: f64) -> Result<Sdf, SdfError> {
        self.smooth(Blend::Union, other, k)
    }
    /// Smooth intersection with blend radius `k`.
    pub fn smooth_intersect(&self, other: &Sdf, k: f64) -> Result<Sdf, SdfError> {
        self.smooth(Blend::Intersect, other, k)
    }
    /// Smooth difference with blend radius `k`.
    pub fn smooth_difference(&self, other: &Sdf, k: f64) -> Result<Sdf, SdfError> {
        self.smooth(Blend::Difference, other, k)
    }
    fn smooth(&self, blend: Blend, other: &Sdf, k: f64) -> Result<Sdf, SdfError> {
        let k = non_negative(blend.name(), "k", k)?;
        if k == 0.0 {
            return Ok(match blend {
                Blend::Union => self.union(other),
                Blend::Intersect => self.intersect(other),
                Blend::Difference => self.difference(other),
            });
        }
        Ok(Sdf::new(Node::Smooth { blend, a: self.clone(), b: other.clone(), k }))
    }
}

/// Polynomial smooth minimum (Inigo Quilez). Its gradient is a convex mix of the inputs' gradients,
/// so it keeps their Lipschitz constant; it lies at most `k/4` below `min(a, b)`.
#[inline]
pub(crate) fn smooth_min<T: Real>(a: T, b: T, k: T, inv_k: T) -> T {
    // Overflowed (infinite) inputs would make b − a NaN.
    let (a, b) = (a.clamp_huge(), b.clamp_huge());
    let half = T::splat(0.5);
    let h = (half + half * (b - a) * inv_k).clamp(T::zero(), T::one());
    T::mix(b, a, h) - k * h * (T::one() - h)
}

/// Polynomial smooth maximum: `−smooth_min(−a, −b)`.
#[inline]
pub(crate) fn smooth_max<T: Real>(a: T, b: T, k: T, inv_k: T) -> T {
    -smooth_min(-a, -b, k, inv_k)
}
