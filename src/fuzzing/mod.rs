//! Arbitrary SDF trees for fuzzing and property tests: bounded depth and node count, parameters
//! always valid (the builders reject invalid ones; [`arbitrary_invalid`] checks that).
//!
//! The generator reads an [`arbitrary::Unstructured`] byte stream, so the `fuzz/` targets and
//! the proptest suite in `tests/` explore the same space of trees.

pub mod differential;
pub mod properties;

use crate::sdf::{self, Material, Sdf};
use arbitrary::{Result, Unstructured};
use glam::DVec3;

/// Depth cap of generated trees.
pub const MAX_DEPTH: usize = 6;
/// Node cap of generated trees (an approximate budget).
pub const MAX_NODES: usize = 48;

fn unit(u: &mut Unstructured) -> Result<f64> {
    Ok(u.int_in_range(0u32..=1_000_000)? as f64 / 1_000_000.0)
}

/// A number in `[lo, hi]`.
pub fn float(u: &mut Unstructured, lo: f64, hi: f64) -> Result<f64> {
    Ok(lo + (hi - lo) * unit(u)?)
}

/// A vector with components in `[lo, hi]`.
pub fn vec(u: &mut Unstructured, lo: f64, hi: f64) -> Result<DVec3> {
    Ok(DVec3::new(float(u, lo, hi)?, float(u, lo, hi)?, float(u, lo, hi)?))
}

fn ok(r: std::result::Result<Sdf, sdf::SdfError>) -> Result<Sdf> {
    r.map_err(|_| arbitrary::Error::IncorrectFormat)
}

/// A random valid tree of at most [`MAX_DEPTH`] levels and about [`MAX_NODES`] nodes.
pub fn arbitrary_tree(u: &mut Unstructured) -> Result<Sdf> {
    let mut budget = MAX_NODES;
    tree(u, MAX_DEPTH, &mut budget)
}

fn leaf(u: &mut Unstructured) -> Result<Sdf> {
    let r = |u: &mut Unstructured| float(u, 0.05, 1.5);
    ok(match u.int_in_range(0u8..=10)? {
        0 => sdf::sphere(r(u)?),
        1 => sdf::box3(vec(u, 0.05, 1.2)?),
        2 => sdf::cube(r(u)?),
        3 => {
            let h = vec(u, 0.1, 1.2)?;
            let rr = float(u, 0.0, h.min_element())?;
            sdf::round_box(h, rr)
        }
        4 => sdf::cylinder(r(u)?, r(u)?),
        5 => sdf::capsule(vec(u, -1.0, 1.0)?, vec(u, -1.0, 1.0)?, float(u, 0.05, 0.6)?),
        6 => sdf::torus(r(u)?, float(u, 0.02, 0.5)?),
        7 => {
            let n = vec(u, -1.0, 1.0)?;
            sdf::plane(if n.length() < 1e-3 { DVec3::Y } else { n }, float(u, -1.0, 1.0)?)
        }
        8 => sdf::octahedron(r(u)?),
        9 => sdf::ellipsoid(vec(u, 0.05, 1.5)?),
        _ => sdf::cone(float(u, 0.05, 1.4)?, r(u)?),
    })
}

fn tree(u: &mut Unstructured, depth: usize, budget: &mut usize) -> Result<Sdf> {
    if depth <= 1 || *budget <= 1 || u.is_empty() {
        *budget = budget.saturating_sub(1);
        return leaf(u);
    }
    *budget -= 1;
    let kind = u.int_in_range(0u8..=21)?;
    let sub = |u: &mut Unstructured, budget: &mut usize| tree(u, depth - 1, budget);
    Ok(match kind {
        0..=3 => leaf(u)?,
        4 => sub(u, budget)?.union(&sub(u, budget)?),
        5 => sub(u, budget)?.intersect(&sub(u, budget)?),
        6 => sub(u, budget)?.difference(&sub(u, budget)?),
        7 => ok(sub(u, budget)?.smooth_union(&sub(u, budget)?, float(u, 0.0, 0.5)?))?,
        8 => ok(sub(u, budget)?.smooth_intersect(&sub(u, budget)?, float(u, 0.0, 0.5)?))?,
        9 => ok(sub(u, budget)?.smooth_difference(&sub(u, budget)?, float(u, 0.0, 0.5)?))?,
        10 => ok(sub(u, budget)?.translate(vec(u, -2.0, 2.0)?))?,
        11 => ok(sub(u, budget)?.rotate(vec(u, -1.0, 1.0)? + DVec3::new(0.0, 1e-3, 0.0), float(u, -4.0, 4.0)?))?,
        12 => ok(sub(u, budget)?.scale(float(u, 0.2, 3.0)?))?,
        13 => ok(sub(u, budget)?.scale_xyz(vec(u, 0.2, 3.0)?))?,
        14 => {
            let child = sub(u, budget)?;
            let b = child.bounds();
            if !b.is_finite() || b.is_empty() {
                return Ok(child);
            }
            // A period that fits the child on each chosen axis (0 leaves the axis alone).
            let extent = b.min.abs().max(b.max.abs()) * 2.0;
            let mut period = DVec3::ZERO;
            for a in 0..3 {
                if u.arbitrary::<bool>()? {
                    period[a] = extent[a] * float(u, 1.0, 2.0)? + 1e-3;
                }
            }
            ok(child.repeat(period))?
        }
        15 => sub(u, budget)?.mirror([u.arbitrary()?, u.arbitrary()?, u.arbitrary()?]),
        16 => ok(sub(u, budget)?.round(float(u, 0.0, 0.3)?))?,
        17 => ok(sub(u, budget)?.shell(float(u, 0.001, 0.2)?))?,
        18 => ok(sub(u, budget)?.twist(float(u, -3.0, 3.0)?))?,
        19 => ok(sub(u, budget)?.bend(float(u, -2.0, 2.0)?))?,
        20 => {
            sub(u, budget)?.material(Material::unlit(vec(u, 0.0, 1.0)?).map_err(|_| arbitrary::Error::IncorrectFormat)?)
        }
        _ => {
            let n = u.int_in_range(2usize..=12)?;
            let mut parts = Vec::with_capacity(n);
            for _ in 0..n {
                parts.push(ok(sub(u, budget)?.translate(vec(u, -3.0, 3.0)?))?);
            }
            Sdf::union_all(&parts).ok_or(arbitrary::Error::IncorrectFormat)?
        }
    })
}

/// Builds one node with a parameter drawn from anywhere (NaN, ∞, negative, zero, huge) and
/// returns whether the builder rejected it and whether it had to (the parameter was invalid).
pub fn arbitrary_invalid(u: &mut Unstructured) -> Result<(bool, bool)> {
    let v = f64::from_bits(u.arbitrary::<u64>()?);
    let valid_positive = v.is_finite() && v > 0.0 && v <= sdf::MAX_PARAM;
    let s = sdf::sphere(1.0).map_err(|_| arbitrary::Error::IncorrectFormat)?;
    Ok(match u.int_in_range(0u8..=5)? {
        0 => (sdf::sphere(v).is_err(), !valid_positive),
        1 => (s.scale(v).is_err(), !valid_positive),
        2 => (sdf::cylinder(1.0, v).is_err(), !valid_positive),
        3 => (s.translate(DVec3::new(v, 0.0, 0.0)).is_err(), !(v.is_finite() && v.abs() <= sdf::MAX_PARAM)),
        4 => (s.smooth_union(&s, v).is_err(), !(0.0..=sdf::MAX_PARAM).contains(&v)),
        _ => (s.twist(v).is_err(), !(v.is_finite() && v.abs() <= sdf::MAX_PARAM)),
    })
}
