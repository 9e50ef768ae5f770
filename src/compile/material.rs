//! Material lookup: which material's surface is nearest. Compiled only when a scene has more than
//! one material; it runs once per hit, not per marching step.

use crate::lanes::{Real, V3};
use crate::sdf::{Blend, Material, Node, Sdf, smooth_max, smooth_min};

use super::distance::node;

/// Distance and material id (as a float lane, exact for small integers) at a point.
pub type MaterialEval<T> = Box<dyn Fn(&V3<T>) -> (T, T) + Send + Sync>;

/// The materials of a scene; id 0 is the scene's default for surfaces without one.
#[derive(Clone, Debug, Default)]
pub struct MaterialTable {
    /// Materials by id.
    pub materials: Vec<Material>,
}

impl MaterialTable {
    fn id_of(&mut self, m: &Material) -> usize {
        if let Some(i) = self.materials.iter().position(|x| x == m) {
            return i;
        }
        self.materials.push(m.clone());
        self.materials.len() - 1
    }
}

/// Collects the tree's materials into `table` (after the default at id 0) and, when there is more
/// than one, compiles the lookup. `None` means every surface uses material 0.
pub fn compile_materials<T: Real>(s: &Sdf, default: &Material, table: &mut MaterialTable) -> Option<MaterialEval<T>> {
    table.materials.clear();
    table.materials.push(default.clone());
    let f = build::<T>(s, 0, table);
    (table.materials.len() > 1).then_some(f)
}

fn build<T: Real>(s: &Sdf, current: usize, table: &mut MaterialTable) -> MaterialEval<T> {
    let id = T::splat(current as f64);
    match s.node() {
        Node::Material { child, material } => {
            let id = table.id_of(material);
            build(child, id, table)
        }
        // Leaves and nodes whose surface is one child's surface carry one id.
        Node::Primitive(_) => {
            let f = node::<T>(s);
            Box::new(move |p| (f(p), id))
        }
        Node::Union(c) | Node::Intersect(c) => {
            let is_union = matches!(s.node(), Node::Union(_));
            let fs: Vec<MaterialEval<T>> = c.iter().map(|c| build(c, current, table)).collect();
            Box::new(move |p| {
                let (mut d, mut m) = fs[0](p);
                for f in &fs[1..] {
                    let (d2, m2) = f(p);
                    let take = if is_union { d2.lt(d) } else { d2.gt(d) };
                    d = T::select(take, d2, d);
                    m = T::select(take, m2, m);
                }
                (d, m)
            })
        }
        Node::Difference(a, b) => {
            let (fa, fb) = (build(a, current, table), build(b, current, table));
            Box::new(move |p| {
                let ((da, ma), (db, mb)) = (fa(p), fb(p));
                let cut = (-db).gt(da);
                (T::select(cut, -db, da), T::select(cut, mb, ma))
            })
        }
        Node::Smooth { blend, a, b, k } => {
            let (fa, fb) = (build(a, current, table), build(b, current, table));
            let (k, inv_k, blend) = (T::splat(*k), T::splat(1.0 / *k), *blend);
            Box::new(move |p| {
                let ((da, ma), (db, mb)) = (fa(p), fb(p));
                match blend {
                    Blend::Union => (smooth_min(da, db, k, inv_k), T::select(db.lt(da), mb, ma)),
                    Blend::Intersect => (smooth_max(da, db, k, inv_k), T::select(db.gt(da), mb, ma)),
                    Blend::Difference => (smooth_max(da, -db, k, inv_k), T::select((-db).gt(da), mb, ma)),
                }
            })
        }
        // Every other node maps space around one child: the distance comes from the node itself,
        // the id from the child's lookup at the point the node maps `p` to.
        _ => wrapped(s, current, table),
    }
}

/// Nodes with one child: the id comes from the child's lookup at the point the node maps `p` to.
fn wrapped<T: Real>(s: &Sdf, current: usize, table: &mut MaterialTable) -> MaterialEval<T> {
    let dist = node::<T>(s);
    let child = s.children()[0].clone();
    let inner = build::<T>(&child, current, table);
    let map = super::distance::point_map::<T>(s);
    Box::new(move |p| (dist(p), inner(&map(p)).1))
}
