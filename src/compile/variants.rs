//! The trees a frame's tiles march: the scene's tree pruned per tile (see
//! [`CullTree`](crate::sdf::CullTree)), compiled once per set of dropped children and kept, so
//! a window or an animation whose tree keeps its shape compiles each variant once.

use super::{Eval, compile, compile_unclamped};
use crate::lanes::Real;
use crate::lanes::V3;
use crate::march::TIGHT_STRETCH;
use crate::sdf::{Aabb, Ball, CullTree, Dropped, Frustum, Probe, Sdf};
use std::collections::HashMap;
use std::sync::{Arc, RwLock};

/// Most variants kept per tree; past it, tiles that need a new one march the full tree.
const MAX_VARIANTS: usize = 1024;
/// Largest tree pruned per tile. Past it a variant costs more to find and compile than it saves
/// (a union of 100 000 spheres: every tile walking 100 000 children, every variant compiling
/// 200 000 nodes); such trees are large unions, which their bounding-volume hierarchy already
/// skips exactly, so tiles march the full tree.
const MAX_PRUNED_NODES: usize = 16_384;

/// One pruned tree, compiled.
pub struct Variant<T: Real> {
    /// Distance.
    pub dist: Eval<T>,
    /// The same for one f32 lane (hand-backs), where the lane type has several.
    pub single: Option<Eval<f32>>,
    /// Nodes of the pruned tree.
    pub nodes: usize,
    /// The box outside which the pruned tree is at least the slack it was pruned for.
    pub reach: Aabb,
    /// The pruned tree's bounds ([`Sdf::bounds`]): where the tile's surfaces lie.
    pub bounds: Aabb,
    /// Whether the pruned tree twists or bends space ([`Sdf::has_warp`]).
    pub warped: bool,
    /// Whether its bound is loose ([`Sdf::stretch`] past [`TIGHT_STRETCH`]): its rays' looks
    /// are kept to their gaps' middle halves.
    pub stretched: bool,
}

impl<T: Real> Variant<T> {
    /// `tree` compiled for `T` (and f32 for hand-backs when `T` has several lanes), with its
    /// reach at `slack`; without the clamp to ±`MAX_COORD` unless `clamped` (see
    /// [`Variants::new`]).
    pub fn new(tree: &Sdf, slack: f64, clamped: bool) -> Self {
        Variant {
            dist: if clamped { compile::<T>(tree) } else { compile_unclamped::<T>(tree) },
            single: (T::LANES > 1).then(|| compile::<f32>(tree)),
            nodes: tree.node_count(),
            reach: tree.bounds_at(slack),
            bounds: tree.bounds(),
            warped: tree.has_warp(),
            stretched: tree.stretch() > TIGHT_STRETCH,
        }
    }
}

/// What a tile should march.
pub enum TileTree<T: Real> {
    /// Nothing of the scene can be seen from the tile: fill it with the background.
    Empty,
    /// The full tree (nothing could be dropped, or the cache is full).
    Full,
    /// A pruned tree.
    Pruned(Arc<Variant<T>>),
}

/// The pruned variants of one tree for one slack.
pub struct Variants<T: Real> {
    tree: Sdf,
    cull: CullTree,
    clamped: bool,
    cache: RwLock<HashMap<Dropped, Arc<Variant<T>>>>,
}

impl<T: Real> Variants<T> {
    /// Variants of `tree` (as compiled: simplified, in the renderer's frame) whose dropped
    /// children are at least `slack` everywhere in the frustum they were dropped for. Unless
    /// `clamped`, their distances skip the clamp of coordinates to ±`MAX_COORD`: for callers
    /// whose points all lie inside that box (the march's), where the clamp changes nothing.
    pub fn new(tree: &Sdf, slack: f64, clamped: bool) -> Self {
        let probe = |s: &Sdf| {
            let f = compile::<f64>(s);
            Probe(Arc::new(move |p| f(&V3::splat(p))))
        };
        let cull = CullTree::with_probes(tree, slack, Some(&probe));
        Variants { tree: tree.clone(), cull, clamped, cache: RwLock::new(HashMap::new()) }
    }
    /// The slack these variants were built for.
    pub fn slack(&self) -> f64 {
        self.cull.slack()
    }
    /// Whether their distances clamp coordinates to ±`MAX_COORD` (see [`new`](Self::new)).
    pub fn clamped(&self) -> bool {
        self.clamped
    }
    /// Whether anything of the tree may be seen inside `f` (its root box alone: cheap).
    #[inline]
    pub fn visible(&self, f: &Frustum) -> bool {
        self.cull.visible(f)
    }
    /// The tree to evaluate inside `f`, compiling it the first time it is needed; `ball`, where
    /// given, holds every point it will be evaluated at (for interval pruning).
    pub fn for_region(&self, f: &Frustum, ball: Option<Ball>) -> TileTree<T> {
        if self.tree.node_count() > MAX_PRUNED_NODES {
            return if self.visible(f) { TileTree::Full } else { TileTree::Empty };
        }
        let Some(dropped) = self.cull.dropped_in(f, ball) else { return TileTree::Empty };
        if dropped == 0 {
            return TileTree::Full;
        }
        {
            // A poisoned lock only means another thread panicked mid-insert: the map is still valid.
            let cache = self.cache.read().unwrap_or_else(|e| e.into_inner());
            if let Some(v) = cache.get(&dropped) {
                return TileTree::Pruned(v.clone());
            }
            if cache.len() >= MAX_VARIANTS {
                return TileTree::Full;
            }
        }
        // Compiled outside the lock, so that the other workers' tiles go on meanwhile (an
        // animated tree compiles its variants afresh every frame); should two workers compile
        // the same variant at once, the first one stored is kept.
        let v = Arc::new(Variant::new(&self.cull.prune(&self.tree, dropped), self.slack(), self.clamped));
        let mut cache = self.cache.write().unwrap_or_else(|e| e.into_inner());
        // Checked again: another worker may have filled the cache meanwhile.
        if cache.len() >= MAX_VARIANTS && !cache.contains_key(&dropped) {
            return TileTree::Full;
        }
        TileTree::Pruned(cache.entry(dropped).or_insert(v).clone())
    }
    /// The tree to evaluate inside the box `b` (shadow and occlusion rays: the box is both the
    /// frustum and the region of the interval pruning).
    pub fn for_box(&self, b: &Aabb) -> TileTree<T> {
        self.for_region(&Frustum::from_box(b), Ball::around(b))
    }
    /// Variants compiled so far.
    pub fn compiled(&self) -> usize {
        self.cache.read().unwrap_or_else(|e| e.into_inner()).len()
    }
}
