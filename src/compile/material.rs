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
        Node::Union(c) | Node::Intersect(c) => {
            let is_union = matches!(s.node(), Node::Union(_));
            let fs: Vec<MaterialEval<T>> = c.iter().map(|c| build(c, current, table, used)).collect();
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
