//! The numbers of generated code: read from the parameter buffer `P` (the GPU path, so new numbers
//! need no new pipeline) or written in place as literals (exported shaders).

use glam::DVec3;

/// Numbers collected while generating code, in buffer order.
#[derive(Clone, Debug, Default)]
pub(crate) struct Numbers {
    /// The parameter buffer's contents.
    pub values: Vec<f32>,
    /// Whether numbers are written into the code instead.
    inline: bool,
}

/// Largest magnitude written: `f32` literals must be finite, and every formula treats 1e30 as
/// unbounded (`clamp_huge`).
const HUGE: f64 = 1e30;

impl Numbers {
    /// Numbers that go into the parameter buffer.
    pub fn buffer() -> Self {
        Numbers { values: Vec::new(), inline: false }
    }
    /// Numbers written into the code.
    pub fn inline() -> Self {
        Numbers { values: Vec::new(), inline: true }
    }
    /// Whether numbers are written into the code.
    pub fn is_inline(&self) -> bool {
        self.inline
    }
    /// The expression for `x`.
    pub fn num(&mut self, x: f64) -> String {
        let x = x.clamp(-HUGE, HUGE) as f32;
        if self.inline {
            return literal(x);
        }
        self.values.push(x);
        slot(self.values.len() - 1)
    }
    /// The expression for a `vec3`.
    pub fn vec3(&mut self, v: DVec3) -> String {
        format!("vec3({}, {}, {})", self.num(v.x), self.num(v.y), self.num(v.z))
    }
    /// The expression for a `vec2`.
    pub fn vec2(&mut self, v: (f64, f64)) -> String {
        format!("vec2({}, {})", self.num(v.0), self.num(v.1))
    }
}

/// Slot `i` of the parameter buffer, a uniform array of `vec4`s (uniform arrays have a 16-byte
/// stride). Uniform memory is what the tree's numbers are: read-only and the same for every pixel,
/// which compilers keep in scalar registers or reload freely; from a storage buffer, lavapipe
/// compiled the showcase's shader in 29 s.
pub(crate) fn slot(i: usize) -> String {
    format!("P[{}].{}", i / 4, ["x", "y", "z", "w"][i % 4])
}

/// An `f32` as a literal both WGSL and GLSL read as a float, with every digit it needs.
pub(crate) fn literal(x: f32) -> String {
    let s = format!("{x:?}");
    if s.contains(['.', 'e']) { s } else { format!("{s}.0") }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_are_floats_and_round_trip() {
        for x in [0.0f32, 1.0, -2.5, 1e-7, 3.4e12, 0.1, 1e30] {
            let s = literal(x);
            assert!(s.contains(['.', 'e']), "{s}");
            assert_eq!(s.parse::<f32>().ok(), Some(x), "{s}");
        }
    }

    #[test]
    fn buffer_numbers_are_indexed_in_order() {
        let mut n = Numbers::buffer();
        assert_eq!(n.num(2.0), "P[0].x");
        assert_eq!(n.vec2((3.0, f64::INFINITY)), "vec2(P[0].y, P[0].z)");
        assert_eq!(n.values, vec![2.0, 3.0, 1e30]);
        let mut i = Numbers::inline();
        assert_eq!(i.vec3(DVec3::new(1.0, -0.5, 2.0)), "vec3(1.0, -0.5, 2.0)");
        assert!(i.values.is_empty());
    }
}
