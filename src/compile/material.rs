//! Material lookup: which material's surface is nearest. Compiled only when a scene has more than
//! one material; it runs once per hit, not per marching step.
//!
//! Two things keep it cheap (it was 9 % of the showcase's instructions when it walked the whole
//! tree node by node): a subtree whose surfaces carry one material is the distance compiler's
//! closure with that id, and a union skips the children its prune boxes rule out.

use crate::lanes::{Real, V3};
use crate::sdf::{Blend, Material, Node, Sdf, smooth_max, smooth_min};

use super::distance::node;
use super::union::{ORDERED, PruneBound, may_be_below, nearest_order};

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

/// Collects the tree's materials into `table` (after the default at id 0) and, when surfaces
/// carry more than one, compiles the lookup. `None` means every surface uses material 0 (a tree
/// whose surfaces all carry one material, the default or not, has just that one, as id 0).
pub fn compile_materials<T: Real>(s: &Sdf, default: &Material, table: &mut MaterialTable) -> Option<MaterialEval<T>> {
    table.materials.clear();
    table.materials.push(default.clone());
    let mut used = Vec::new();
    let f = build::<T>(s, 0, table, &mut used);
    used.sort_unstable();
    used.dedup();
    if let [only] = used[..] {
        table.materials.swap(0, only);
        table.materials.truncate(1);
        return None;
    }
    (table.materials.len() > 1).then_some(f)
}

/// The lookup of `s` inside a material `current`; the ids its leaves carry are added to `used`.
fn build<T: Real>(s: &Sdf, current: usize, table: &mut MaterialTable, used: &mut Vec<usize>) -> MaterialEval<T> {
    let mut ids = Vec::new();
    leaf_ids(s, current, table, &mut ids);
    ids.sort_unstable();
    ids.dedup();
    if let [only] = ids[..] {
        // One material on every surface below: the id is known, the distance is the compiled one.
        used.push(only);
        let (f, id) = (node::<T>(s), T::splat(only as f64));
        return Box::new(move |p| (f(p), id));
    }
    let id = T::splat(current as f64);
    match s.node() {
        Node::Material { child, material } => {
            let id = table.id_of(material);
            build(child, id, table, used)
        }
        // Leaves and nodes whose surface is one child's surface carry one id.
        Node::Primitive(_) => {
            used.push(current);
            let f = node::<T>(s);
            Box::new(move |p| (f(p), id))
        }
        // Nodes whose distance is their child's at a mapped point: the child's lookup gives both.
        Node::Rigid { child, .. } | Node::Mirror { child, .. } => {
            let inner = build(child, current, table, used);
            let map = super::distance::point_map::<T>(s);
            Box::new(move |p| inner(&map(p)))
        }
        Node::Scale { child, s: k } => {
            let inner = build(child, current, table, used);
            let map = super::distance::point_map::<T>(s);
            let k = T::splat(*k);
            Box::new(move |p| {
                let (d, m) = inner(&map(p));
                (d * k, m)
            })
        }
        Node::Union(c) => union(c, current, table, used),
        Node::Intersect(c) => {
            let fs: Vec<MaterialEval<T>> = c.iter().map(|c| build(c, current, table, used)).collect();
            Box::new(move |p| {
                let (mut d, mut m) = fs[0](p);
                for f in &fs[1..] {
                    let (d2, m2) = f(p);
                    let take = d2.gt(d);
                    d = T::select(take, d2, d);
                    m = T::select(take, m2, m);
                }
                (d, m)
            })
        }
        Node::Difference(a, b) => {
            let (fa, fb) = (build(a, current, table, used), build(b, current, table, used));
            Box::new(move |p| {
                let ((da, ma), (db, mb)) = (fa(p), fb(p));
                let cut = (-db).gt(da);
                (T::select(cut, -db, da), T::select(cut, mb, ma))
            })
        }
        Node::Smooth { blend, a, b, k } => {
            let (fa, fb) = (build(a, current, table, used), build(b, current, table, used));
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
        _ => wrapped(s, current, table, used),
    }
}

/// Adds to `ids` the material id of each leaf of `s` inside material `current` (registering the
/// materials met in `table`, in the order [`build`] meets them).
fn leaf_ids(s: &Sdf, current: usize, table: &mut MaterialTable, ids: &mut Vec<usize>) {
    match s.node() {
        Node::Material { child, material } => {
            let id = table.id_of(material);
            leaf_ids(child, id, table, ids);
        }
        Node::Primitive(_) => ids.push(current),
        _ => s.children().into_iter().for_each(|c| leaf_ids(c, current, table, ids)),
    }
}

/// The nearest child so far of a union's lookup: its distance, id, and place among the children.
#[derive(Clone, Copy)]
struct Nearest<T: Real> {
    d: T,
    id: T,
    rank: T,
}

impl<T: Real> Nearest<T> {
    /// Takes `(d, id)` of the child at `rank` on the lanes where it is nearer, or as near and
    /// earlier: the first nearest child wins, whatever order the children are visited in.
    #[inline(always)]
    fn offer(&mut self, (d, id): (T, T), rank: T) {
        let take = d.lt(self.d) | (d.le(self.d) & rank.lt(self.rank));
        *self = Nearest {
            d: T::select(take, d, self.d),
            id: T::select(take, id, self.id),
            rank: T::select(take, rank, self.rank),
        };
    }
}

/// The lookup of a union: the nearest child's distance and id (the first of equally near ones).
/// Children without a prune box go first, then the boxed ones nearest box first (on the first
/// lane), each only where its box leaves it a lane to be nearer on or as near: outside its box
/// a child is at least its bound, so one skipped where the bound exceeds the minimum everywhere
/// (by more than the bound's rounding) would not have been taken. The same distance and id as
/// visiting every child in order.
fn union<T: Real>(c: &[Sdf], current: usize, table: &mut MaterialTable, used: &mut Vec<usize>) -> MaterialEval<T> {
    let (mut plain, mut boxed) = (Vec::new(), Vec::new());
    for (k, c) in c.iter().enumerate() {
        let (f, rank) = (build::<T>(c, current, table, used), T::splat(k as f64));
        match PruneBound::<T>::of(c) {
            Some(bound) => boxed.push((f, rank, bound)),
            None => plain.push((f, rank)),
        }
    }
    Box::new(move |p| {
        let inf = T::splat(f64::INFINITY);
        let mut near = Nearest { d: inf, id: T::zero(), rank: inf };
        for (f, rank) in &plain {
            near.offer(f(p), *rank);
        }
        let (mut lbs, mut order) = ([T::zero(); ORDERED], [0usize; ORDERED]);
        let n = nearest_order(&boxed, |(_, _, b)| b, p, &mut lbs, &mut order);
        // A bound is rounded like any other value: one that exceeds the minimum by less than a
        // generous allowance for that (10⁻⁵ of the point's largest coordinate) keeps the child,
        // which may still be as near as the minimum and earlier.
        let allowance = T::splat(1e-5) * (T::one() + p.x.abs().max(p.y.abs()).max(p.z.abs()));
        let may_take = |lb: T, d: T| may_be_below(lb, d + allowance);
        for &i in &order[..n] {
            let (f, rank, _) = &boxed[i];
            if may_take(lbs[i], near.d) {
                near.offer(f(p), *rank);
            }
        }
        for (f, rank, bound) in &boxed[n..] {
            if may_take(bound.lower(p), near.d) {
                near.offer(f(p), *rank);
            }
        }
        (near.d, near.id)
    })
}

/// Nodes with one child: the id comes from the child's lookup at the point the node maps `p` to.
fn wrapped<T: Real>(s: &Sdf, current: usize, table: &mut MaterialTable, used: &mut Vec<usize>) -> MaterialEval<T> {
    let dist = node::<T>(s);
    let child = s.children()[0].clone();
    let inner = build::<T>(&child, current, table, used);
    let map = super::distance::point_map::<T>(s);
    Box::new(move |p| (dist(p), inner(&map(p)).1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sdf::sphere;
    use glam::DVec3;

    #[test]
    fn one_material_on_every_surface_needs_no_lookup() {
        let shiny = Material::normal_phong(1.0, 10.0).unwrap();
        let tree = sphere(1.0).unwrap().union(&sphere(0.5).unwrap()).rotate_y(0.3).unwrap().material(shiny.clone());
        let mut table = MaterialTable::default();
        assert!(compile_materials::<f32>(&tree, &Material::article(), &mut table).is_none());
        assert_eq!(table.materials, vec![shiny]);
    }

    /// A union's lookup, which skips children by their boxes and visits them nearest box first,
    /// gives every lane the bits of the minimum over the children's own closures, and the id of
    /// the first child at that minimum: ties between coincident children of different materials
    /// included, lane by lane at points spread across the packet.
    fn union_lookup_is_the_first_nearest_child<T: Real>() {
        use crate::compile::{Eval, compile};
        use crate::sdf::{box3, plane, torus};
        let m = |ks: f64| Material::normal_phong(ks, 10.0).unwrap();
        let at = |s: Sdf, x: f64, z: f64| s.translate(DVec3::new(x, 0.5, z)).unwrap();
        let children = [
            at(sphere(0.5).unwrap(), -1.5, 0.0).material(m(0.1)),
            at(box3(DVec3::splat(0.4)).unwrap(), 0.0, 0.0).material(m(0.2)),
            // The same box again, another material: where both are nearest the first wins.
            at(box3(DVec3::splat(0.4)).unwrap(), 0.0, 0.0).material(m(0.3)),
            at(torus(0.4, 0.1).unwrap(), 1.5, 0.2).material(m(0.4)),
            plane(DVec3::Y, 0.0).unwrap().material(m(0.5)),
            at(sphere(0.3).unwrap(), 0.7, -1.0).material(m(0.6)),
        ];
        let tree = children[1..].iter().fold(children[0].clone(), |u, c| u.union(c));
        let mut table = MaterialTable::default();
        let lookup = compile_materials::<T>(&tree, &Material::article(), &mut table).expect("six materials");
        let own: Vec<(Eval<T>, f64)> = children
            .iter()
            .map(|c| {
                let Node::Material { material, .. } = c.node() else { unreachable!("each child has one") };
                let id = table.materials.iter().position(|x| x == material).expect("in the table");
                (compile::<T>(c), id as f64)
            })
            .collect();
        for i in 0..4000 {
            let p = V3::<T>::from_lanes(|l| {
                let a = (i * T::LANES + l) as f64 * 0.37;
                DVec3::new(2.5 * a.sin(), 0.05 * (i % 31) as f64 - 0.2, 1.6 * (0.7 * a).cos())
            });
            let (d, id) = lookup(&p);
            for l in 0..T::LANES {
                let values: Vec<f64> = own.iter().map(|(f, _)| f(&p).lane(l)).collect();
                let nearest = values.iter().copied().fold(f64::INFINITY, f64::min);
                let first = values.iter().position(|&v| v == nearest).expect("finite");
                let q = p.lane(l);
                assert_eq!(d.lane(l).to_bits(), T::splat(nearest).lane(0).to_bits(), "distance at {q}");
                assert_eq!(id.lane(l), own[first].1, "id at {q} (distances {values:?})");
            }
        }
    }

    #[test]
    fn a_union_lookup_is_the_first_nearest_child_on_every_lane_type() {
        use crate::compile::same_bits::for_every_lane_type;
        for_every_lane_type!(union_lookup_is_the_first_nearest_child);
    }

    #[test]
    fn two_materials_are_told_apart_through_transforms() {
        let (red, blue) = (Material::article(), Material::normal_phong(0.5, 4.0).unwrap());
        let a = sphere(1.0).unwrap().translate(DVec3::new(-2.0, 0.0, 0.0)).unwrap().material(red);
        let b = sphere(1.0).unwrap().scale(0.5).unwrap().translate(DVec3::new(2.0, 0.0, 0.0)).unwrap().material(blue);
        let tree = a.union(&b).rotate_y(0.0).unwrap();
        let mut table = MaterialTable::default();
        let lookup = compile_materials::<f64>(&tree, &Material::article(), &mut table).expect("two materials");
        let at = |x: f64| lookup(&V3::splat(DVec3::new(x, 0.0, 0.0)));
        let (da, ia) = at(-2.0);
        let (db, ib) = at(2.0);
        assert_eq!((ia, ib), (0.0, 1.0), "the default is red here, so red is id 0");
        assert!((da + 1.0).abs() < 1e-12 && (db + 0.5).abs() < 1e-12, "{da} {db}");
    }
}
