// octomarch's distance formulas in WGSL: one function per primitive and operator, each the
// shader twin of the Rust formula named beside it (src/sdf), checked against the f64 oracle by
// the GPU evaluator test. Written in the subset of WGSL that translates line by line to GLSL.

// A material (sdf::Material): kind 0 unlit (colour in ka), 1 Phong, 2 Phong coloured by the normal.
struct Mat {
    kind: u32,
    ka: vec3<f32>,
    kd: vec3<f32>,
    ks: vec3<f32>,
    shininess: f32,
}

// Lane::clamp_huge: keeps overflowed values finite, so differences of them are not NaN.
fn clamp_huge(x: f32) -> f32 {
    return clamp(x, -1e30, 1e30);
}

// Lane::sign_nonzero: −1 where negative, +1 elsewhere.
fn sign_nonzero(x: f32) -> f32 {
    return select(1.0, -1.0, x < 0.0);
}

// V3::normalize_or_zero.
fn normalize_or_zero(v: vec3<f32>) -> vec3<f32> {
    let len: f32 = length(v);
    return select(vec3(0.0), v / len, len > 0.0);
}

// primitives::box_distance.
fn sd_box(p: vec3<f32>, hb: vec3<f32>) -> f32 {
    let q: vec3<f32> = abs(p) - hb;
    return length(max(q, vec3(0.0))) + min(max(q.x, max(q.y, q.z)), 0.0);
}

// primitives::capped_cylinder: `along` the axis, `across` the distance from it.
fn sd_capped_cylinder(along: f32, across: f32, r: f32, half_h: f32) -> f32 {
    let dx: f32 = across - r;
    let dy: f32 = abs(along) - half_h;
    return min(max(dx, dy), 0.0) + length(vec2(max(dx, 0.0), max(dy, 0.0)));
}

// Leaf::Capsule.
fn sd_capsule(p: vec3<f32>, a: vec3<f32>, ba: vec3<f32>, inv: f32, r: f32) -> f32 {
    let pa: vec3<f32> = p - a;
    let h: f32 = clamp(dot(pa, ba) * inv, 0.0, 1.0);
    return length(pa - ba * h) - r;
}

// Leaf::Torus.
fn sd_torus(p: vec3<f32>, major: f32, minor: f32) -> f32 {
    return length(vec2(length(p.xz) - major, p.y)) - minor;
}

// primitives::octahedron_distance.
fn sd_octahedron(p0: vec3<f32>, s: f32) -> f32 {
    let p: vec3<f32> = abs(p0);
    let m: f32 = p.x + p.y + p.z - s;
    let cx: bool = 3.0 * p.x < m;
    let cy: bool = 3.0 * p.y < m;
    let cz: bool = 3.0 * p.z < m;
    let q: vec3<f32> = select(select(p.zxy, p.yzx, cy), p, cx);
    let k: f32 = clamp(0.5 * (q.z - q.y + s), 0.0, s);
    let edge: f32 = length(vec3(q.x, q.y - s + k, q.z - k));
    return select(m * 0.5773502691896258, edge, cx || cy || cz);
}

// Leaf::Cone: Inigo Quilez's exact capped cone, apex at (0, h, 0).
fn sd_cone(p: vec3<f32>, height: f32, qx: f32, qy: f32, inv_qq: f32, inv_qx: f32) -> f32 {
    let wx: f32 = length(p.xz);
    let wy: f32 = p.y - height;
    let ta: f32 = clamp((wx * qx + wy * qy) * inv_qq, 0.0, 1.0);
    let ax: f32 = wx - qx * ta;
    let ay: f32 = wy - qy * ta;
    let tb: f32 = clamp(wx * inv_qx, 0.0, 1.0);
    let bx: f32 = wx - qx * tb;
    let by: f32 = wy - qy;
    let d: f32 = min(ax * ax + ay * ay, bx * bx + by * by);
    let s: f32 = max(-(wx * qy - wy * qx), -(wy - qy));
    return sqrt(d) * sign_nonzero(s);
}

// csg::smooth_min: the polynomial smooth minimum.
fn smooth_min(a0: f32, b0: f32, k: f32, inv_k: f32) -> f32 {
    let a: f32 = clamp_huge(a0);
    let b: f32 = clamp_huge(b0);
    let h: f32 = clamp(0.5 + 0.5 * (b - a) * inv_k, 0.0, 1.0);
    let g: f32 = 1.0 - h;
    return a * h + b * g - k * h * g;
}

// csg::smooth_max.
fn smooth_max(a: f32, b: f32, k: f32, inv_k: f32) -> f32 {
    return -smooth_min(-a, -b, k, inv_k);
}

// domain::repeat_point, one axis.
fn repeat_axis(v: f32, period: f32) -> f32 {
    return v - period * floor(v * (1.0 / period) + 0.5);
}

// domain::twist_point: rotation about +Y by k·y.
fn twist_point(p: vec3<f32>, k: f32) -> vec3<f32> {
    let a: f32 = p.y * k;
    let s: f32 = sin(a);
    let c: f32 = cos(a);
    return vec3(c * p.x - s * p.z, p.y, s * p.x + c * p.z);
}

// domain::bend_point: rotation about +Z by k·x.
fn bend_point(p: vec3<f32>, k: f32) -> vec3<f32> {
    let a: f32 = p.x * k;
    let s: f32 = sin(a);
    let c: f32 = cos(a);
    return vec3(c * p.x + s * p.y, c * p.y - s * p.x, p.z);
}

// domain::warp_correct (bend): the local Lipschitz bound 1 + |k|·ρ, solved for the ball.
fn warp_correct(f0: f32, rho0: f32, k0: f32) -> f32 {
    let f: f32 = clamp_huge(f0);
    let rho: f32 = clamp_huge(rho0);
    let k: f32 = abs(k0);
    let a: f32 = 1.0 + k * rho;
    return 2.0 * f / (a + sqrt(a * a + 4.0 * k * abs(f)));
}

// domain::twist_correct: the twist's exact shear norm, solved for the ball.
fn twist_correct(f0: f32, rho0: f32, k0: f32) -> f32 {
    let f: f32 = clamp_huge(f0);
    let rho: f32 = clamp_huge(rho0);
    let k: f32 = abs(k0);
    let s: f32 = k * rho;
    return 2.0 * f / (s + sqrt(s * s + 4.0 * k * abs(f) + 4.0));
}

// WarpRing::distance: the child's box swept about the warp axis, cut to its shell about the origin.
fn warp_ring(p: vec3<f32>, rho: f32, h: f32, centre: vec2<f32>, hb: vec2<f32>, shell: vec2<f32>) -> f32 {
    let ring: f32 = sd_box(vec3(rho - centre.x, h - centre.y, 0.0), vec3(hb.x, hb.y, 1e30));
    let r: f32 = clamp_huge(length(p));
    return max(ring, abs(r - shell.x) - shell.y);
}

// distance::sphere_at, for a sphere large next to its distance from the camera: the cancellation
// of |q − c| − r done in f64 at compile time (k = |c|² − r²).
fn sphere_far(q0: vec3<f32>, c: vec3<f32>, r: f32, k: f32) -> f32 {
    let q: vec3<f32> = clamp(q0, vec3(-1e15), vec3(1e15));
    return (dot(q, q - 2.0 * c) + k) / (length(q - c) + r);
}
