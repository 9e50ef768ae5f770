//! The SDF tree: node types, the builder API, validation, bounds, exactness and Lipschitz factors.
//!
//! A tree is immutable and shared (`Sdf` is an `Arc`); building a node validates its parameters,
//! so a tree that exists is a tree that can be evaluated. One file per node family holds the
//! builder functions and the distance formulas (generic over [`Real`](crate::Real)) together.

mod bounds;
mod csg;
mod cull;
mod domain;
mod error;
mod frustum;
mod material;
mod primitives;
mod prune;
mod relocate;
mod simplify;
mod transform;

pub use bounds::{Aabb, RayClip};
pub use csg::Blend;
pub use cull::{Ball, CullTree, Dropped, Probe};
pub use error::{MAX_PARAM, SdfError};
pub use frustum::{Frustum, Plane};
pub use material::{Material, Rgb};
pub use primitives::{box3, capsule, cone, cube, cylinder, ellipsoid, octahedron, plane, round_box, sphere, torus};
pub use prune::{PruneBox, prune_box};
pub use relocate::{relocate, unturn};
pub use simplify::simplify;

pub(crate) use csg::{smooth_max, smooth_min};
pub(crate) use domain::{
    WarpRing, bend_point, repeat_point, scaled_primitive, twist_correct, twist_point, warp_correct,
};
pub(crate) use primitives::{Leaf, box_distance};

use glam::{DMat3, DVec3};
use std::sync::Arc;

/// A signed distance function: a shared, immutable, validated tree of [`Node`]s.
///
/// Node count and depth are computed once at construction (saturating), so limits on untrusted
/// scripts cost O(1) per node, even for trees that share subtrees.
#[derive(Clone, Debug)]
pub struct Sdf {
    node: Arc<Node>,
    count: usize,
    depth: usize,
}

/// A primitive shape (leaf of the tree). Sizes are half extents; +Y is up, shapes with an axis
/// (cylinder, cone, torus) stand along it.
#[derive(Clone, Debug, PartialEq)]
pub enum Primitive {
    /// Sphere at the origin.
    Sphere {
        /// Radius.
        r: f64,
    },
    /// Axis-aligned box.
    Box {
        /// Half extents.
        half: DVec3,
    },
    /// Box whose edges are rounded (outer size stays `half`).
    RoundBox {
        /// Half extents of the whole box.
        half: DVec3,
        /// Radius of the rounded edges.
        r: f64,
    },
    /// Capped cylinder along +Y.
    Cylinder {
        /// Radius.
        r: f64,
        /// Half height.
        half_h: f64,
    },
    /// A segment swept by a ball.
    Capsule {
        /// One end of the segment.
        a: DVec3,
        /// The other end.
        b: DVec3,
        /// Radius of the ball.
        r: f64,
    },
    /// Torus in the XZ plane.
    Torus {
        /// Ring radius (centre to tube centre).
        major: f64,
        /// Tube radius.
        minor: f64,
    },
    /// Half-space `dot(p, normal) <= offset`.
    Plane {
        /// Outward normal, unit length.
        normal: DVec3,
        /// Offset of the boundary along the normal.
        offset: f64,
    },
    /// Regular octahedron `|x| + |y| + |z| <= s`.
    Octahedron {
        /// Distance from the centre to each vertex.
        s: f64,
    },
    /// Ellipsoid (its function is a bound, not exact).
    Ellipsoid {
        /// Semi-axes.
        radii: DVec3,
    },
    /// Capped cone, apex at (0, height, 0), base disc on y = 0.
    Cone {
        /// Half angle at the apex, radians.
        angle: f64,
        /// Height from base to apex.
        height: f64,
    },
}

/// One node of the tree.
#[derive(Clone, Debug, PartialEq)]
pub enum Node {
    /// A primitive shape.
    Primitive(Primitive),
    /// `min` over the children (n-ary, flattened).
    Union(Vec<Sdf>),
    /// `max` over the children (n-ary, flattened).
    Intersect(Vec<Sdf>),
    /// `max(a, −b)`: `a` with `b` carved away.
    Difference(Sdf, Sdf),
    /// Polynomial smooth blend of two shapes.
    Smooth {
        /// Which blend.
        blend: Blend,
        /// The first shape.
        a: Sdf,
        /// The second shape (the one carved away, for a smooth difference).
        b: Sdf,
        /// Blend radius, `> 0`.
        k: f64,
    },
    /// Rigid motion: the shape is rotated by `rot`, then moved by `offset`.
    Rigid {
        /// The shape moved.
        child: Sdf,
        /// Rotation.
        rot: DMat3,
        /// Translation, after the rotation.
        offset: DVec3,
    },
    /// Uniform scale with the article's correction `f(p / s)·s`.
    Scale {
        /// The shape scaled.
        child: Sdf,
        /// Scale factor, `> 0`.
        s: f64,
    },
    /// Non-uniform scale with the min-factor correction `f(p / s)·min(s)`.
    ScaleXyz {
        /// The shape scaled.
        child: Sdf,
        /// Scale factor per axis, each `> 0`.
        s: DVec3,
    },
    /// Infinite repetition.
    Repeat {
        /// The shape repeated (it must fit in its cell).
        child: Sdf,
        /// Period per axis (0 = not repeated on that axis).
        period: DVec3,
    },
    /// Mirror: the positive side of each chosen axis is reflected onto the negative side.
    Mirror {
        /// The shape mirrored.
        child: Sdf,
        /// Which axes (x, y, z) are mirrored.
        axes: [bool; 3],
    },
    /// Rounding: `f − r` (grows the shape by `r`).
    Round {
        /// The shape rounded.
        child: Sdf,
        /// Rounding radius.
        r: f64,
    },
    /// Onion shell: `|f| − thickness`.
    Shell {
        /// The shape hollowed.
        child: Sdf,
        /// Half the shell's thickness.
        thickness: f64,
    },
    /// Twist about +Y.
    Twist {
        /// The shape twisted.
        child: Sdf,
        /// Radians per unit of height.
        k: f64,
    },
    /// Bend about +Z.
    Bend {
        /// The shape bent.
        child: Sdf,
        /// Radians per unit along X.
        k: f64,
    },
    /// Assigns a material to everything below.
    Material {
        /// The shape coloured.
        child: Sdf,
        /// Its material.
        material: Material,
    },
}

/// Trees are equal when they have the same shape and numbers; shared subtrees compare by
/// pointer first, so comparing a tree with itself (or with an edit sharing most of it) is cheap.
impl PartialEq for Sdf {
    fn eq(&self, o: &Sdf) -> bool {
        Arc::ptr_eq(&self.node, &o.node) || (self.count == o.count && self.depth == o.depth && *self.node == *o.node)
    }
}

impl Sdf {
    pub(crate) fn new(node: Node) -> Sdf {
        let mut s = Sdf { node: Arc::new(node), count: 1, depth: 1 };
        let (count, depth) =
            s.children().iter().fold((1usize, 0usize), |(n, d), c| (n.saturating_add(c.count), d.max(c.depth)));
        s.count = count;
        s.depth = depth + 1;
        s
    }
    /// The shared root, for cheap identity tests.
    pub fn shared(&self) -> &Arc<Node> {
        &self.node
    }
    /// The root node.
    pub fn node(&self) -> &Node {
        &self.node
    }
    /// The direct children of the root node.
    pub fn children(&self) -> Vec<&Sdf> {
        match self.node() {
            Node::Primitive(_) => vec![],
            Node::Union(c) | Node::Intersect(c) => c.iter().collect(),
            Node::Difference(a, b) | Node::Smooth { a, b, .. } => vec![a, b],
            Node::Rigid { child, .. }
            | Node::Scale { child, .. }
            | Node::ScaleXyz { child, .. }
            | Node::Repeat { child, .. }
            | Node::Mirror { child, .. }
            | Node::Round { child, .. }
            | Node::Shell { child, .. }
            | Node::Twist { child, .. }
            | Node::Bend { child, .. }
            | Node::Material { child, .. } => vec![child],
        }
    }
    /// Number of nodes with shared subtrees counted each time they are used (what compiling costs).
    pub fn node_count(&self) -> usize {
        self.count
    }
    /// Depth of the tree (a leaf has depth 1).
    pub fn depth(&self) -> usize {
        self.depth
    }
    /// Short name of the root node's kind, as the scene language spells it.
    pub fn kind(&self) -> &'static str {
        match self.node() {
            Node::Primitive(p) => p.name(),
            Node::Union(_) => "union",
            Node::Intersect(_) => "intersect",
            Node::Difference(..) => "difference",
            Node::Smooth { blend, .. } => blend.name(),
            Node::Rigid { .. } => "transform",
            Node::Scale { .. } => "scale",
            Node::ScaleXyz { .. } => "scale_xyz",
            Node::Repeat { .. } => "repeat",
            Node::Mirror { .. } => "mirror",
            Node::Round { .. } => "round",
            Node::Shell { .. } => "shell",
            Node::Twist { .. } => "twist",
            Node::Bend { .. } => "bend",
            Node::Material { .. } => "material",
        }
    }
    /// Whether the function is the exact Euclidean distance everywhere (otherwise it is a bound:
    /// same sign, never larger in magnitude than the true distance).
    pub fn is_exact(&self) -> bool {
        match self.node() {
            Node::Primitive(p) => !matches!(p, Primitive::Ellipsoid { .. }),
            Node::Rigid { child, .. } | Node::Scale { child, .. } | Node::Material { child, .. } => child.is_exact(),
            Node::Union(c) | Node::Intersect(c) => c.len() == 1 && c[0].is_exact(),
            _ => false,
        }
    }
    /// The Lipschitz constant this node guarantees for its output, given its children's. Every
    /// correction in octomarch keeps this at most 1, which is what makes sphere tracing safe.
    ///
    /// One exception is reported as infinite: a repetition of a shape whose function is only a
    /// bound. It still never overestimates (the nearest copy is always among those evaluated),
    /// but which copies are evaluated changes at cell walls, and a bound's far copies can dip
    /// below the near ones, so the function may jump there. Found by the `no_overestimate` fuzzer.
    pub fn lipschitz(&self) -> f64 {
        if let Node::Repeat { child, .. } = self.node()
            && !child.is_exact()
        {
            return f64::INFINITY;
        }
        self.children().iter().map(|c| c.lipschitz()).fold(1.0, f64::max)
    }
    /// Whether the tree twists or bends space anywhere: the function is then a bound that curves
    /// along straight rays, so the way it fell over one step says little about the next.
    pub fn has_warp(&self) -> bool {
        matches!(self.node(), Node::Twist { .. } | Node::Bend { .. }) || self.children().iter().any(|c| c.has_warp())
    }
    /// The largest ratio between a non-uniform scale's factors, or an ellipsoid's radii,
    /// anywhere in the tree (1 where there is none): how far below the distance their
    /// min-factor bounds may read.
    pub fn stretch(&self) -> f64 {
        let own = match self.node() {
            Node::ScaleXyz { s, .. } => s.max_element() / s.min_element(),
            Node::Primitive(Primitive::Ellipsoid { radii }) => radii.max_element() / radii.min_element(),
            _ => 1.0,
        };
        self.children().iter().map(|c| c.stretch()).fold(own, f64::max)
    }
    /// Conservative axis-aligned bounds of the shape's interior (may be infinite).
    pub fn bounds(&self) -> Aabb {
        bounds::of(self)
    }
    /// The box holding every point where the function is below `level` (≥ 0).
    pub fn bounds_at(&self, level: f64) -> Aabb {
        bounds::level(self, level)
    }
}

impl Primitive {
    /// The scene-language name.
    pub fn name(&self) -> &'static str {
        match self {
            Primitive::Sphere { .. } => "sphere",
            Primitive::Box { .. } => "box",
            Primitive::RoundBox { .. } => "round_box",
            Primitive::Cylinder { .. } => "cylinder",
            Primitive::Capsule { .. } => "capsule",
            Primitive::Torus { .. } => "torus",
            Primitive::Plane { .. } => "plane",
            Primitive::Octahedron { .. } => "octahedron",
            Primitive::Ellipsoid { .. } => "ellipsoid",
            Primitive::Cone { .. } => "cone",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trees_compare_by_shape_and_numbers() {
        let build = |r: f64| sphere(r).unwrap().union(&cube(0.5).unwrap()).rotate_y(0.3).unwrap();
        let (a, b, c) = (build(1.0), build(1.0), build(1.5));
        assert!(a == b, "built twice, the same tree");
        assert!(a != c, "one radius differs");
        assert!(a != a.translate(DVec3::X).unwrap(), "one more node");
        assert!(a == a.clone(), "shared");
    }
}
