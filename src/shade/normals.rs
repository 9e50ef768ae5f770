//! Surface normals as the normalised gradient of the distance function.

use crate::compile::Eval;
use crate::lanes::{Real, V3};
use crate::march::NormalMode;

/// The unit normal at `p`: central differences (6 evaluations, the article's `estimateNormal`)
/// or the tetrahedral stencil (4). A zero gradient gives the zero vector, never NaN.
#[inline]
pub fn normal<T: Real>(f: &Eval<T>, p: V3<T>, h: f64, mode: NormalMode) -> (V3<T>, u32) {
    let hh = T::splat(h);
    let z = T::zero();
    match mode {
        NormalMode::Central => {
            let d = |o: V3<T>| f(&(p + o)) - f(&(p - o));
            let g = V3::new(d(V3::new(hh, z, z)), d(V3::new(z, hh, z)), d(V3::new(z, z, hh)));
            (g.normalize_or_zero(), 6)
        }
        NormalMode::Tetra => {
            let k = |x: f64, y: f64, zz: f64| V3::new(T::splat(x), T::splat(y), T::splat(zz));
            let (k0, k1, k2, k3) = (k(1.0, -1.0, -1.0), k(-1.0, -1.0, 1.0), k(-1.0, 1.0, -1.0), k(1.0, 1.0, 1.0));
            let s = |k: V3<T>| k * f(&(p + k * hh));
            ((s(k0) + s(k1) + s(k2) + s(k3)).normalize_or_zero(), 4)
        }
    }
}
