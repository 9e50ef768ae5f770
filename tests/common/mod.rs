//! Shared test fixtures: a catalogue with every node kind, and deterministic random points.
#![allow(dead_code)]

use octomarch::Sdf;
use octomarch::*;

/// A small deterministic generator (xorshift64*), so failures reproduce.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    pub fn point(&mut self, r: f64) -> DVec3 {
        DVec3::new(self.range(-r, r), self.range(-r, r), self.range(-r, r))
    }
    /// A point uniformly inside the ball of radius r around c.
    pub fn in_ball(&mut self, c: DVec3, r: f64) -> DVec3 {
        loop {
            let p = self.point(1.0);
            if p.length_squared() <= 1.0 {
                return c + p * r;
            }
        }
    }
}

/// Every node kind of the tree, each with parameters that exercise it.
pub fn catalogue() -> Vec<(&'static str, Sdf)> {
    let s = |r| sphere(r).unwrap();
    let b = || box3(dvec3(0.6, 0.4, 0.8)).unwrap();
    vec![
        ("sphere", s(1.0)),
        ("box", b()),
        ("cube", cube(0.7).unwrap()),
        ("round_box", round_box(dvec3(0.8, 0.5, 0.6), 0.2).unwrap()),
        ("cylinder", cylinder(0.5, 0.9).unwrap()),
        ("capsule", capsule(dvec3(-0.5, -0.3, 0.1), dvec3(0.6, 0.4, -0.2), 0.3).unwrap()),
        ("torus", torus(0.9, 0.25).unwrap()),
        ("plane", plane(dvec3(0.3, 1.0, -0.2), -0.4).unwrap()),
        ("octahedron", octahedron(0.9).unwrap()),
        ("ellipsoid", ellipsoid(dvec3(1.0, 0.5, 0.7)).unwrap()),
        ("cone", cone(0.5, 1.2).unwrap()),
        (
            "union",
            Sdf::union_all(&[s(0.5).translate(dvec3(0.6, 0.0, 0.0)).unwrap(), b(), torus(0.8, 0.1).unwrap()]).unwrap(),
        ),
        ("intersect", b().intersect(&s(0.7))),
        ("difference", b().difference(&s(0.6).translate(dvec3(0.3, 0.3, 0.3)).unwrap())),
        ("smooth_union", s(0.6).smooth_union(&b().translate(dvec3(0.5, 0.0, 0.0)).unwrap(), 0.3).unwrap()),
        ("smooth_intersect", s(0.9).smooth_intersect(&b(), 0.2).unwrap()),
        ("smooth_difference", b().smooth_difference(&s(0.5).translate(dvec3(0.0, 0.4, 0.0)).unwrap(), 0.25).unwrap()),
        ("translate", b().translate(dvec3(0.3, -0.2, 0.5)).unwrap()),
        ("rotate_x", b().rotate_x(0.7).unwrap()),
        ("rotate_y", b().rotate_y(-1.1).unwrap()),
        ("rotate_z", b().rotate_z(2.3).unwrap()),
        ("rotate", b().rotate(dvec3(1.0, 2.0, -0.5), 0.9).unwrap()),
        ("scale", b().scale(1.7).unwrap()),
        ("scale_xyz", b().scale_xyz(dvec3(2.0, 0.5, 1.2)).unwrap()),
        ("repeat", s(0.3).translate(dvec3(0.1, 0.0, 0.0)).unwrap().repeat(dvec3(1.0, 0.0, 0.8)).unwrap()),
        ("repeat3", box3(dvec3(0.1, 0.3, 0.2)).unwrap().rotate_z(0.3).unwrap().repeat(dvec3(0.9, 1.0, 0.5)).unwrap()),
        ("mirror", s(0.4).translate(dvec3(0.7, 0.2, 0.0)).unwrap().mirror_x()),
        ("round", b().round(0.15).unwrap()),
        ("shell", s(0.8).shell(0.05).unwrap()),
        ("twist", box3(dvec3(0.4, 1.0, 0.2)).unwrap().twist(1.5).unwrap()),
        ("bend", box3(dvec3(1.0, 0.1, 0.2)).unwrap().bend(0.8).unwrap()),
        ("material", b().material(Material::unlit(dvec3(1.0, 0.0, 0.0)).unwrap())),
        ("union_bvh", {
            let mut parts: Vec<Sdf> = (0..14)
                .map(|i| {
                    let a = i as f64 * 0.45;
                    let shape = if i % 2 == 0 { s(0.25) } else { box3(dvec3(0.2, 0.15, 0.25)).unwrap() };
                    shape.translate(dvec3(1.6 * a.cos(), 0.1 * i as f64 - 0.6, 1.6 * a.sin())).unwrap()
                })
                .collect();
            parts.push(plane(dvec3(0.0, 1.0, 0.0), -1.5).unwrap());
            parts.push(ellipsoid(dvec3(0.3, 0.6, 0.2)).unwrap().scale_xyz(dvec3(1.0, 0.5, 2.0)).unwrap());
            Sdf::union_all(&parts).unwrap()
        }),
        ("ball_union", {
            // Spheres of one radius are fused into one closure; the odd radius and the box are not.
            let ball = |r: f64, c: DVec3| s(r).translate(c).unwrap();
            let balls = [dvec3(0.9, 0.0, 0.0), dvec3(-0.9, 0.1, 0.0), dvec3(0.0, 0.0, 0.9), dvec3(0.2, -0.8, -0.3)];
            let mut parts: Vec<Sdf> = balls.iter().map(|&c| ball(0.3, c)).collect();
            parts.push(ball(0.5, dvec3(0.0, 0.9, 0.0)));
            parts.push(s(0.3));
            parts.push(box3(dvec3(0.2, 0.6, 0.2)).unwrap());
            Sdf::union_all(&parts).unwrap()
        }),
        ("quarter_turns", {
            // Rotations by quarter turns pick and negate coordinates instead of multiplying.
            let bar = || cylinder(0.2, 0.9).unwrap().translate(dvec3(0.1, 0.2, -0.1)).unwrap();
            let half_pi = std::f64::consts::FRAC_PI_2;
            Sdf::union_all(&[
                bar().rotate_x(half_pi).unwrap(),
                bar().rotate_z(-half_pi).unwrap().rotate_y(half_pi).unwrap().translate(dvec3(0.3, 0.0, 0.2)).unwrap(),
                bar().rotate(dvec3(1.0, 1.0, 0.0), std::f64::consts::PI).unwrap(),
            ])
            .unwrap()
        }),
        ("large_sphere", s(100.0).translate(dvec3(0.0, -100.5, 0.3)).unwrap()),
        ("nested", {
            let nut =
                cube(0.9).unwrap().intersect(&s(1.2)).difference(&cylinder(0.5, 1.0).unwrap().rotate_x(1.57).unwrap());
            nut.rotate_y(0.4).unwrap().scale(0.8).unwrap().translate(dvec3(0.1, 0.2, 0.0)).unwrap()
        }),
    ]
}

/// The node kinds whose functions are exact distances (not bounds).
pub const EXACT: &[&str] = &[
    "sphere",
    "box",
    "cube",
    "round_box",
    "cylinder",
    "capsule",
    "torus",
    "plane",
    "octahedron",
    "cone",
    "translate",
    "rotate_x",
    "rotate_y",
    "rotate_z",
    "rotate",
    "scale",
    "material",
];

/// Peak signal-to-noise ratio of two RGBA8 buffers over RGB, in dB (infinite when equal).
pub fn psnr(a: &[u8], b: &[u8]) -> f64 {
    let (mut se, mut n) = (0.0f64, 0usize);
    for (pa, pb) in a.chunks(4).zip(b.chunks(4)) {
        for c in 0..3 {
            let d = pa[c] as f64 - pb[c] as f64;
            se += d * d;
            n += 1;
        }
    }
    if se == 0.0 { f64::INFINITY } else { 10.0 * (255.0f64 * 255.0 / (se / n as f64)).log10() }
}

/// Fraction of pixels hit in one frame and not the other.
pub fn hit_mismatch(a: &Frame, b: &Frame) -> f64 {
    let n = (a.width * a.height) as usize;
    assert_eq!(a.depth.len(), n, "hit masks need the depth buffer");
    (0..n).filter(|&i| a.is_hit(i) != b.is_hit(i)).count() as f64 / n as f64
}

/// A directory of its own under the system's temporary one for a test's files: removed when
/// dropped, unless the test is failing, when it is kept (and named) for a look at what was left.
pub struct ScratchDir(std::path::PathBuf);

impl ScratchDir {
    /// An empty directory `octomarch-{name}-{pid}`.
    pub fn new(name: &str) -> ScratchDir {
        let d = std::env::temp_dir().join(format!("octomarch-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap_or_else(|e| panic!("cannot create {}: {e}", d.display()));
        ScratchDir(d)
    }
}

impl std::ops::Deref for ScratchDir {
    type Target = std::path::Path;
    fn deref(&self) -> &std::path::Path {
        &self.0
    }
}

impl AsRef<std::path::Path> for ScratchDir {
    fn as_ref(&self) -> &std::path::Path {
        &self.0
    }
}

impl Drop for ScratchDir {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("kept {} for a look", self.0.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}
