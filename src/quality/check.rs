//! `octomarch check`: sampling checks on every node of a scene's tree — NaN at finite points, the
//! largest observed Lipschitz ratio, and overestimations (a point of the ball of radius f(p)
//! around p that is inside) — naming the worst node by its path.

use crate::compile::compile;
use crate::lanes::{Real, V3, f32x8};
use crate::sdf::{Aabb, Node, Sdf, simplify};
use glam::DVec3;

/// Findings for one node.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct NodeFindings {
    /// Path from the root, e.g. `transform/union[1]/difference[0]/intersect[1]/sphere`.
    pub path: String,
    /// Points sampled.
    pub samples: usize,
    /// Evaluations that gave NaN at a finite point (f64 or the SIMD path).
    pub nan: usize,
    /// Largest |f(p) − f(q)| / |p − q| seen.
    pub max_lipschitz: f64,
    /// Ball samples found inside (f < −tolerance) although f(p) promised an empty ball.
    pub overestimations: usize,
}

/// The whole check.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct CheckReport {
    /// Points sampled over all nodes.
    pub samples: usize,
    /// NaN results at finite points.
    pub nan: usize,
    /// Largest Lipschitz ratio seen anywhere.
    pub max_lipschitz: f64,
    /// Overestimations anywhere.
    pub overestimations: usize,
    /// The node with the most overestimations (then NaN, then the largest ratio).
    pub worst: Option<NodeFindings>,
    /// Nodes checked.
    pub nodes: usize,
}

/// Tolerance of the ball test, relative to 1 + f(p) (f64 rounding, with a wide margin).
pub const TOLERANCE: f64 = 1e-9;

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn in_box(&mut self, b: &Aabb) -> DVec3 {
        DVec3::new(self.next(), self.next(), self.next()) * (b.max - b.min) + b.min
    }
    fn direction(&mut self) -> DVec3 {
        loop {
            let v = DVec3::new(self.next(), self.next(), self.next()) * 2.0 - DVec3::ONE;
            let l = v.length_squared();
            if l > 1e-6 && l <= 1.0 {
                return v / l.sqrt();
            }
        }
    }
}

fn label(s: &Sdf) -> String {
    match s.node() {
        Node::Rigid { rot, offset, .. } if *rot == glam::DMat3::IDENTITY && *offset != DVec3::ZERO => {
            "translate".into()
        }
        Node::Rigid { .. } => "rotate".into(),
        _ => s.kind().into(),
    }
}

fn collect<'a>(s: &'a Sdf, path: String, out: &mut Vec<(String, &'a Sdf)>, cap: usize) {
    if out.len() >= cap {
        return;
    }
    out.push((path.clone(), s));
    let children = s.children();
    let many = children.len() > 1;
    for (i, c) in children.into_iter().enumerate() {
        let step = if many { format!("[{i}]/{}", label(c)) } else { format!("/{}", label(c)) };
        collect(c, format!("{path}{step}"), out, cap);
    }
}

/// Where to sample a node: its interior bounds grown by half their size (at least one unit), or
/// a 4-unit box around the origin for unbounded shapes.
fn region(s: &Sdf) -> Aabb {
    let b = s.bounds();
    if b.is_finite() && !b.is_empty() {
        b.expand((b.half_extents().max_element() * 0.5).max(1.0))
    } else {
        Aabb::centered(DVec3::splat(4.0))
    }
}

/// Checks `sdf` with `samples` points at the root and a share of them at every other node
/// (at most `max_nodes` nodes, depth first).
pub fn check(sdf: &Sdf, samples: usize, max_nodes: usize) -> CheckReport {
    // The simplified tree is what gets compiled, and its n-ary unions give short paths.
    let sdf = &simplify(sdf);
    let mut nodes = Vec::new();
    collect(sdf, label(sdf), &mut nodes, max_nodes);
    let mut report = CheckReport { nodes: nodes.len(), ..CheckReport::default() };
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut findings = Vec::with_capacity(nodes.len());
    for (k, (path, node)) in nodes.iter().enumerate() {
        let n = if k == 0 { samples } else { (samples / 8).max(64) };
        let (f, packet) = (compile::<f64>(node), compile::<f32x8>(node));
        let eval = |p: DVec3| f(&V3::new(p.x, p.y, p.z));
        let b = region(node);
        let scale = (b.max - b.min).max_element();
        let mut nf = NodeFindings { path: path.clone(), samples: n, ..NodeFindings::default() };
        let mut batch = Vec::with_capacity(8);
        for _ in 0..n {
            let p = rng.in_box(&b);
            batch.push(p);
            let d = eval(p);
            if d.is_nan() {
                nf.nan += 1;
                continue;
            }
            let q = p + rng.direction() * scale * (1e-3 + 0.2 * rng.next());
            let ratio = (eval(q) - d).abs() / (q - p).length();
            if ratio.is_nan() {
                nf.nan += 1;
            } else {
                nf.max_lipschitz = nf.max_lipschitz.max(ratio);
            }
            if d > 0.0 {
                for _ in 0..4 {
                    let r = d * 0.999 * rng.next().cbrt();
                    if eval(p + rng.direction() * r) < -TOLERANCE * (1.0 + d) {
                        nf.overestimations += 1;
                    }
                }
            }
            if batch.len() == 8 {
                let v = packet(&V3::from_lanes(|i| batch[i]));
                nf.nan += (0..8).filter(|&i| v.lane(i).is_nan()).count();
                batch.clear();
            }
        }
        report.samples += n;
        report.nan += nf.nan;
        report.overestimations += nf.overestimations;
        report.max_lipschitz = report.max_lipschitz.max(nf.max_lipschitz);
        findings.push(nf);
    }
    report.worst = findings.into_iter().max_by(|a, b| {
        (a.overestimations, a.nan).cmp(&(b.overestimations, b.nan)).then(a.max_lipschitz.total_cmp(&b.max_lipschitz))
    });
    report
}
