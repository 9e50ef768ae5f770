//! Rigid motions compiled into the closure of what they move: a moved primitive is one closure
//! (the motion inlined into the leaf's, one call fewer an evaluation), and a rotation by whole
//! quarter turns (the article's cylinders turned by 90°, mirrored layouts) picks and negates
//! coordinates instead of a 3×3 product (a rotated cylinder of Part 6: 20.7 ns an evaluation of
//! 16 lanes as two closures and a product, 12.4 unrotated).

use super::distance::Eval;
use crate::lanes::{Real, V3};
use glam::{DMat3, DVec3};

/// An entry this close to 0 or ±1 is taken as that: `cos(π/2)` in f64 is 6.1e-17, and a
/// rotation by 1e-14 moves a point 10⁴ away by 1e-10, far below f32's resolution there.
const SNAP: f64 = 1e-14;

/// Where each local coordinate comes from: `local[i] = sign[i] · q[axis[i]]`, `q` the point
/// less the offset, when every column of `rot` is a signed unit axis (and the three differ).
pub(super) fn quarter_turns(rot: &DMat3) -> Option<([usize; 3], DVec3)> {
    let mut axis = [0; 3];
    let mut sign = DVec3::ONE;
    // local = rotᵀ·q: local[i] is the i-th column of rot dotted with q.
    for (i, col) in [rot.x_axis, rot.y_axis, rot.z_axis].into_iter().enumerate() {
        let unit = (0..3).find(|&a| (col[a].abs() - 1.0).abs() <= SNAP)?;
        if (0..3).any(|a| a != unit && col[a].abs() > SNAP) {
            return None;
        }
        axis[i] = unit;
        sign[i] = col[unit].signum();
    }
    (axis[0] != axis[1] && axis[1] != axis[2] && axis[0] != axis[2]).then_some((axis, sign))
}

/// `f` at `rotᵀ·(p − offset)`: the child of a rigid motion at the point it sees.
pub(super) fn rigid<T: Real, F>(f: F, rot: &DMat3, offset: DVec3) -> Eval<T>
where
    F: Fn(&V3<T>) -> T + Send + Sync + 'static,
{
    let off = V3::<T>::splat(offset);
    if *rot == DMat3::IDENTITY {
        return Box::new(move |p| f(&(*p - off)));
    }
    let Some((axis, sign)) = quarter_turns(rot) else {
        // The rows of rotᵀ are the columns of rot.
        let rows = V3::<T>::rows_of_transpose(rot);
        return Box::new(move |p| f(&(*p - off).mat_mul(&rows)));
    };
    let sign = V3::<T>::splat(sign);
    macro_rules! pick {
        ($a:ident, $b:ident, $c:ident) => {
            Box::new(move |p: &V3<T>| {
                let q = *p - off;
                f(&V3::new(q.$a, q.$b, q.$c).mul_elem(sign))
            })
        };
    }
    match axis {
        [0, 1, 2] => pick!(x, y, z),
        [0, 2, 1] => pick!(x, z, y),
        [1, 0, 2] => pick!(y, x, z),
        [1, 2, 0] => pick!(y, z, x),
        [2, 0, 1] => pick!(z, x, y),
        _ => pick!(z, y, x),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn quarter_turns_are_recognised_and_others_not() {
        let x = DMat3::from_rotation_x(FRAC_PI_2);
        // A quarter turn about x: local = (q.x, q.z, −q.y).
        assert_eq!(quarter_turns(&x), Some(([0, 2, 1], DVec3::new(1.0, 1.0, -1.0))));
        let yz = DMat3::from_rotation_y(FRAC_PI_2) * DMat3::from_rotation_z(-FRAC_PI_2);
        let (axis, sign) = quarter_turns(&yz).expect("quarter turns");
        let q = DVec3::new(0.3, -1.7, 2.9);
        let local = DVec3::new(sign.x * q[axis[0]], sign.y * q[axis[1]], sign.z * q[axis[2]]);
        assert!((local - yz.transpose() * q).length() < 1e-12);
        assert_eq!(quarter_turns(&DMat3::from_rotation_x(0.3)), None);
        assert_eq!(quarter_turns(&DMat3::from_rotation_x(FRAC_PI_2 + 1e-9)), None);
    }
}
