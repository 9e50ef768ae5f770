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

/// How deep binary unions and intersections may nest before they are flattened where they are
/// built: loop-built chains stay within the tree depth limit, and flattening a chain of `n`
/// operands every `CHAIN_DEPTH` steps costs `n²/2·CHAIN_DEPTH` copies of a shared pointer in all
/// (100 000 spheres: about 4·10⁷).
pub(crate) const CHAIN_DEPTH: usize = 128;

/// The node `node` (a union if `union`, else an intersection), flattened where nodes of its kind
/// nest [`CHAIN_DEPTH`] deep in it.
fn chain(node: Node, union: bool) -> Sdf {
    let s = Sdf::new(node);
    if s.depth() <= CHAIN_DEPTH || chain_depth(&s, union) < CHAIN_DEPTH {
        return s;
    }
    let operands = operands(&s, union);
    Sdf::new(if union { Node::Union(operands) } else { Node::Intersect(operands) })
}

/// The children of `s` if it is a union (`union`) or an intersection (otherwise).
fn same_kind(s: &Sdf, union: bool) -> Option<&[Sdf]> {
    match (s.node(), union) {
        (Node::Union(c), true) | (Node::Intersect(c), false) => Some(c),
        _ => None,
    }
}

/// How many nodes of its own kind `s` nests along its deepest such path, counted up to
/// [`CHAIN_DEPTH`] (a walk of at most that many steps).
fn chain_depth(s: &Sdf, union: bool) -> usize {
    let (mut depth, mut at) = (0, s);
    while let Some(children) = same_kind(at, union) {
        depth += 1;
        let deepest = children.iter().filter(|c| same_kind(c, union).is_some()).max_by_key(|c| c.depth());
        match deepest {
            Some(c) if depth < CHAIN_DEPTH => at = c,
            _ => break,
        }
    }
    depth
}

/// The operands of the nested unions (intersections) that `s` is made of, in order; iterative,
/// so a chain of any length costs no stack.
fn operands(s: &Sdf, union: bool) -> Vec<Sdf> {
    let (mut out, mut stack) = (Vec::new(), vec![s.clone()]);
    while let Some(x) = stack.pop() {
        match same_kind(&x, union) {
            Some(children) => stack.extend(children.iter().rev().cloned()),
            None => out.push(x),
        }
    }
    out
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
    /// Union with `other` (`min(a, b)`). Binary, O(1), except where a chain of unions (a loop's
    /// `s = s | x`) has grown 128 deep: it is flattened into one n-ary node then,
    /// so such chains never nest deeper than that ([`simplify`](super::simplify) flattens the
    /// rest before compiling).
    pub fn union(&self, other: &Sdf) -> Sdf {
        chain(Node::Union(vec![self.clone(), other.clone()]), true)
    }
    /// Intersection with `other` (`max(a, b)`); chains are flattened as for [`Sdf::union`].
    pub fn intersect(&self, other: &Sdf) -> Sdf {
        chain(Node::Intersect(vec![self.clone(), other.clone()]), false)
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
    let g = T::one() - h;
    // a·h + b·(1 − h), not b + (a − b)·h: where the children are k apart (h = 0 or 1) this is
    // exactly the nearer one, the value per-tile pruning keeps of the blend there. The other
    // form rounds a − b to the farther child's precision: the showcase's blob was 6e-8 off at
    // its surface, and its pruned normals 1/255 apart on seven pixels.
    a * h + b * g - k * h * g
}

/// Polynomial smooth maximum: `−smooth_min(−a, −b)`.
#[inline]
pub(crate) fn smooth_max<T: Real>(a: T, b: T, k: T, inv_k: T) -> T {
    -smooth_min(-a, -b, k, inv_k)
}

#[cfg(test)]
mod tests {
    use super::{smooth_max, smooth_min};

    /// Children at least `k` apart: the blend is the nearer (farther) child to the bit in f32,
    /// the value per-tile pruning keeps of it, also where that child is tiny beside the other.
    #[test]
    fn a_decided_blend_is_exactly_one_child() {
        let k = 0.35f32;
        let pairs = [(1.3e-5f32, 0.9f32), (-2.7e-6, 0.5), (0.0137, 12.0), (3.0, -0.2), (7.1e-4, -41.3), (0.4, 0.75)];
        for (a, b) in pairs {
            assert_eq!(smooth_min(a, b, k, 1.0 / k).to_bits(), a.min(b).to_bits(), "min of {a}, {b}");
            assert_eq!(smooth_max(a, b, k, 1.0 / k).to_bits(), a.max(b).to_bits(), "max of {a}, {b}");
        }
        // Within k the blend lies below both, by at most k/4.
        let (a, b) = (0.1f32, 0.2f32);
        let s = smooth_min(a, b, k, 1.0 / k);
        assert!(s < a && s >= a - k / 4.0, "{s}");
    }
}
