// One pixel of an octomarch frame: the ray, the march, the normal, the material and the shading,
// each the shader twin of the CPU's code for one lane (src/march/state.rs, src/shade). The scene's
// tree (`sdf`, `material_id`), its settings (`c_*`, constants) and its lights and materials are
// generated in front of this file, and so are the march's rule constants (PROBE, PROBE_MAX,
// OMEGA_MARGIN, OMEGA_MAX, AIM_PAST, AIM_RATE, EARLY_PROBE, CONVERGED, MORE_LOOKS, LOOKS_PER_PROBE_REACH,
// NARROW, FINE_STEP, FINE_SLOPE, CAP_HIT_FACTOR, EPS_FLOOR: src/march's; GRAZING_NORMAL: src/shade's;
// written from Rust). Points are relative to the
// camera's eye, which is the origin.

// What a march found (march::MarchResult for one ray).
struct Marched {
    t: f32,
    steps: f32,
    hit: bool,
    exhausted: bool,
}

// The colour of a pixel with the ray's outcome.
struct Pixel {
    rgb: vec3<f32>,
    t: f32,
    steps: f32,
    hit: bool,
}

// A NaN test the compiler may not fold away (WGSL lets it assume there are none).
fn is_nan(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7fffffffu) > 0x7f800000u;
}

// MarchParams::epsilon: the hit threshold at distance t.
fn epsilon_at(t: f32, eps_rel: f32) -> f32 {
    return max(c_eps_abs() + eps_rel * t, EPS_FLOOR * t);
}

// The offset h along axis a (0, 1, 2).
fn axis_offset(a: u32, h: f32) -> vec3<f32> {
    return vec3(select(0.0, h, a == 0u), select(0.0, h, a == 1u), select(0.0, h, a == 2u));
}


// LaneState::close_grazing: where the last two distances, extrapolated, reach zero before the
// ray's end, the point just past the root is tried, and a sign change is bisected onto the
// surface. Returns (t, 1) for a hit, (0, 0) otherwise.
//
// Every loop that evaluates the tree starts at `loop_start()`, 0 but not known to the compiler:
// shader compilers inline the tree at every call and unroll loops of known trip count, and one
// copy of a large tree per iteration made compiling a showcase frame take minutes.
fn close_grazing(dir: vec3<f32>, last_t: f32, prev_d: f32, last_step: f32, t1: f32, eps_rel: f32) -> vec2<f32> {
    if (!(last_step > 0.0)) {
        return vec2(0.0, 0.0);
    }
    // One evaluation a pass: the last point, the point past the root, then up to 32 bisections.
    var lo: f32 = last_t;
    var hi: f32 = last_t;
    var d_lo: f32 = 0.0;
    for (var i: u32 = loop_start(); i < 34u; i = i + 1u) {
        let at: f32 = select(select((lo + hi) * 0.5, hi, i == 1u), last_t, i == 0u);
        let d: f32 = sdf(dir * at);
        if (i == 0u) {
            d_lo = d;
            let slope: f32 = (prev_d - d) / last_step;
            let root: f32 = last_t + d / max(slope, 1e-30);
            hi = root + (root - last_t) * 0.25 + epsilon_at(root, eps_rel);
            if (!(slope > 0.0 && d > 0.0 && hi < t1)) {
                return vec2(0.0, 0.0);
            }
        } else if (i == 1u) {
            if (!(d < 0.0)) {
                return vec2(0.0, 0.0);
            }
        } else {
            if (d < 0.0) {
                hi = at;
            } else {
                lo = at;
                d_lo = d;
            }
            if (!(hi - lo > epsilon_at(lo, eps_rel))) {
                break;
            }
        }
    }
    // The bracket's outer end, one sphere step on with refinement.
    return vec2(select(lo, lo + d_lo, REFINE), 1.0);
}

// march::march for one ray from the origin along `dir`, t in [t0, t1): LaneState::step each
// step (which with refinement puts a hit one sphere step on), the grazing checks and the step
// cap's rule.
fn march(dir: vec3<f32>, t0: f32, t1: f32, eps_rel: f32) -> Marched {
    var t: f32 = t0;
    var alive: bool = t0 < t1;
    var hit: bool = false;
    var exhausted: bool = false;
    var steps: f32 = 0.0;
    // With slopes the first step is not over-relaxed (no slope sizes it yet: first_omega).
    var w: f32 = select(c_omega(), 1.0, SLOPES);
    var prev_d: f32 = 0.0;
    var prev_step: f32 = 0.0;
    var last_step: f32 = 0.0;
    var best_d: f32 = 1e38;
    var best_t: f32 = t0;
    var probing: bool = false;
    var probe_from: f32 = t0;
    var probe_d: f32 = 0.0;
    var reach: f32 = PROBE;
    var looking: bool = false;
    var look_from: f32 = t0;
    var look_d: f32 = 0.0;
    var looks_left: f32 = MORE_LOOKS;
    var fine: bool = false;
    let max_steps: u32 = u32(c_max_steps());
    var n: u32 = 0u;
    // Stepping stops for a grazing check or the cap, both handled below, so the tree's code
    // appears once for them (see `loop_start`).
    while (alive) {
        while (alive && n < max_steps) {
            n = n + 1u;
            let d: f32 = sdf(dir * t);
            steps = steps + 1.0;
            var ok: bool = true;
            if (OVER_RELAX) {
                if (abs(d) + abs(prev_d) < prev_step) {
                    // Overshot: back to the last point known safe, without over-relaxation.
                    t = t - prev_step + prev_d;
                    w = 1.0;
                    prev_step = 0.0;
                    ok = false;
                }
                if (SLOPES && ok && prev_step > 0.0) {
                    // The step from here, sized by how fast the last one closed in (OMEGA_MARGIN).
                    let fell: f32 = clamp(prev_d - d, 0.0, prev_step);
                    w = clamp(2.0 * OMEGA_MARGIN * prev_step / (prev_step + fell), 1.0, OMEGA_MAX);
                }
            }
            if (CAP_BEST && ok) {
                // d/t below the best's, multiplied out (LaneState::step).
                if (d * max(best_t, 1e-30) < best_d * max(t, 1e-30)) {
                    best_d = d;
                    best_t = t;
                }
            }
            let eps: f32 = epsilon_at(t, eps_rel);
            var h: bool = false;
            // Over-relaxed, but only a safe step where that would reach the ray's end, after
            // which nothing checks it (LaneState::relaxed_step).
            let relaxed: f32 = select(w * d, d, OVER_RELAX && t + w * d >= t1);
            var advance: f32 = relaxed;
            var aside: bool = false;
            if (REFINE) {
                // A hit is inside, and only inside (LaneState::step).
                let close: bool = ok && d < 0.0;
                let probed: bool = ok && probing;
                let looked: bool = ok && looking;
                let look_hit: bool = looked && close;
                let look_miss: bool = looked && !close;
                let crossed: bool = probed && close;
                let span: f32 = t - probe_from;
                let gap: bool = probed && !crossed && probe_d + d < span;
                // A look that missed within ε/8 looks on, into the part of the gap towards its
                // nearer end if that is open, else the other (LaneState::resolve_gap).
                let more: bool = look_miss && looks_left >= 1.0 && d < eps * CONVERGED;
                let before_open: bool = probe_d + d < span;
                let after_open: bool = d + look_d < look_from - t;
                let towards_after: bool = after_open && look_d < probe_d;
                let before: bool = more && before_open && !towards_after;
                let after: bool = more && !before && after_open;
                if (before) {
                    look_from = t;
                    look_d = d;
                }
                if (after) {
                    probe_from = t;
                    probe_d = d;
                }
                // Looks that give up with the far end within ε/8, the distance falling towards it:
                // march the gap finely from its safe end to where the line through its ends reaches
                // zero, a quarter on (LaneState::resolve_gap, FINE_STEP).
                let slope_run: f32 = max(look_d * (look_from - probe_from) / max(probe_d - look_d, 1e-30) * 1.25, look_d);
                let fine_to: f32 = look_from + slope_run;
                let fine_from: bool = look_miss && !(before || after) && look_d < eps * CONVERGED && probe_d - look_d > (look_from - probe_from) * FINE_SLOPE && looks_left >= 1.0;
                let marching_fine: bool = ok && fine;
                let look_on: bool = before || after;
                if (look_on || fine_from) {
                    looks_left = looks_left - 1.0;
                }
                let hi: f32 = select(look_from, t, gap);
                let d_hi: f32 = select(look_d, d, gap);
                // Where the gap is crossed if the distance falls and rises at one rate (the CPU's
                // march says why): it divides in the ratio of its ends' distances, kept to its
                // middle half and between the ends' unbounding spheres.
                let sum: f32 = probe_d + d_hi;
                let ratio: f32 = select(0.5, probe_d / max(sum, 1e-30), sum > 0.0);
                // A gap's first look takes the ratio as it is where the bound is tight (aim_dips).
                let share: f32 = select(clamp(ratio, 0.25, 0.75), ratio, AIM_DIPS && gap);
                let dip: f32 = min(max(probe_from + (hi - probe_from) * share, probe_from + probe_d), hi - d_hi);
                let to_gap: f32 = select(dip, probe_from + probe_d, fine_from) - t;
                let plain: bool = ok && !looked && !crossed && !gap;
                let inside: bool = plain && close;
                h = look_hit || crossed || inside;
                if (h) {
                    // One sphere step on from where the hit's distance was read, none for a ray
                    // that starts inside (LaneState's).
                    let started_inside: bool = inside && steps <= 1.0;
                    t = select(t, probe_from, crossed) + select(select(d, probe_d, crossed), 0.0, started_inside);
                }
                // A probe aims past the surface the closing rate predicts, and may start from up
                // to EARLY_PROBE ε where that lies within its longest reach (LaneState::aim).
                // The closing rate (prev_d - d) / prev_step, kept as a fraction (Closing).
                let last: f32 = max(prev_step, 1e-30);
                let slowest: f32 = last * AIM_RATE;
                let aimed: bool = SLOPES && prev_step > 0.0 && prev_d - d > slowest;
                let to_surface: f32 = d * last / max(prev_d - d, slowest) + eps * AIM_PAST;
                let longest: f32 = d + eps * PROBE_MAX;
                let early: bool = aimed && d < eps * EARLY_PROBE && to_surface <= longest;
                let probe: bool = plain && !inside && !marching_fine && (d < eps || early);
                if (fine_from) {
                    look_from = fine_to;
                }
                let back: f32 = look_from - t;
                let into_gap: bool = gap || look_on;
                looking = into_gap;
                if (gap) {
                    look_from = t;
                    look_d = d;
                }
                probing = probe;
                if (probe) {
                    probe_from = t;
                    probe_d = d;
                    // Each probe earns back a share of a further look, by its reach.
                    looks_left = min(looks_left + reach * LOOKS_PER_PROBE_REACH, MORE_LOOKS);
                }
                aside = probe || gap || look_miss || marching_fine;
                let ordinary: f32 = select(relaxed, max(max(d, eps * FINE_STEP), t * 2.0 * 1.1920929e-7), marching_fine);
                let probe_step: f32 = select(d + eps * reach, min(max(to_surface, d + eps * reach), longest), aimed);
                advance = select(select(select(ordinary, probe_step, probe), back, look_miss), to_gap, into_gap || fine_from);
                // A fine march ends at its end (kept in look_from) or on a hit.
                fine = fine_from || (marching_fine && !inside && t + advance < look_from);
                let doubled: f32 = min(reach + reach, PROBE_MAX);
                // Looks that gave up on a narrow dip: probe on from the shortest reach (NARROW).
                let given_up: bool = look_miss && !look_on && look_d < eps * NARROW;
                reach = select(select(PROBE, reach, (gap || look_miss) && !given_up), doubled, probe);
            } else {
                h = ok && d < eps;
            }
            hit = hit || h;
            ok = ok && !h;
            if (ok) {
                prev_d = d;
                prev_step = select(advance, 0.0, aside);
                if (advance > 0.0) {
                    last_step = advance;
                }
                t = t + advance;
            }
            alive = alive && !h && !(ok && t >= t1);
            if (alive && GRAZING_CHECK > 0u && n % max(GRAZING_CHECK, 1u) == 0u) {
                break;
            }
        }
        if (!alive) {
            break;
        }
        // A grazing check is due (LaneState::check_grazing), or the ray is at the cap
        // (retire_capped: the best candidate if it is a hit, else a grazed surface ahead, else a
        // miss). At the cap with a check due, the check comes first, as on the CPU.
        let due: bool = GRAZING_CHECK > 0u && n % max(GRAZING_CHECK, 1u) == 0u;
        let capped: bool = n >= max_steps;
        let best_hit: bool = CAP_BEST && best_d < CAP_HIT_FACTOR * epsilon_at(best_t, eps_rel);
        // With refinement the candidate goes one sphere step on (retire_capped).
        let best_at: f32 = select(best_t, best_t + best_d, REFINE);
        if (capped) {
            exhausted = true;
            alive = false;
            if (!CAP_BEST) {
                break;
            }
            if (!due && best_hit) {
                t = best_at;
                hit = true;
                break;
            }
        }
        let closed: vec2<f32> = close_grazing(dir, t, prev_d, last_step, t1, eps_rel);
        if (closed.y > 0.0) {
            t = closed.x;
            hit = true;
            alive = false;
        } else if (capped && due && best_hit) {
            t = best_at;
            hit = true;
        }
    }
    return Marched(t, steps, hit, exhausted);
}

// shade::normal: the tetrahedral stencil or central differences.
fn normal_at(p: vec3<f32>) -> vec3<f32> {
    let h: f32 = c_normal_eps();
    var g: vec3<f32> = vec3(0.0);
    if (NORMALS_TETRA) {
        // k0 = (1, −1, −1), k1 = (−1, −1, 1), k2 = (−1, 1, −1), k3 = (1, 1, 1).
        for (var i: u32 = loop_start(); i < 4u; i = i + 1u) {
            let k: vec3<f32> = vec3(
                select(-1.0, 1.0, i == 0u || i == 3u),
                select(-1.0, 1.0, i >= 2u),
                select(-1.0, 1.0, i == 1u || i == 3u)
            );
            g = g + k * sdf(p + k * h);
        }
        return normalize_or_zero(g);
    }
    // Central differences: f(p + h·e) − f(p − h·e) per axis e.
    for (var j: u32 = loop_start(); j < 6u; j = j + 1u) {
        let sign: f32 = select(-1.0, 1.0, j % 2u == 0u);
        g = g + axis_offset(j / 2u, sign) * sdf(p + axis_offset(j / 2u, sign * h));
    }
    return normalize_or_zero(g);
}

// shade::ambient_occlusion: five samples along the normal out to AO_REACH.
fn occlusion_at(p: vec3<f32>, n: vec3<f32>) -> f32 {
    var occ: f32 = 0.0;
    var sca: f32 = 1.0;
    for (var i: u32 = loop_start(); i < 5u; i = i + 1u) {
        let h: f32 = 0.01 + (0.13 - 0.01) * f32(i) / 4.0;
        occ = occ + (h - sdf(p + n * h)) * sca;
        sca = sca * 0.95;
    }
    return clamp(1.0 - 3.0 * c_ao_strength() * occ, 0.0, 1.0);
}

// shadow::longest_step.
fn shadow_longest_step(t: f32) -> f32 {
    return max(0.5, t * 0.2);
}

// shade::soft_shadow for one ray (the open-space skips change no result, so they are left out):
// the smallest k·d/t over the march towards the light, with the dips between samples looked at.
fn soft_shadow(p: vec3<f32>, l: vec3<f32>, max_t: f32, k: f32) -> f32 {
    var res: f32 = 1.0;
    var t: f32 = 1e-3;
    var previous: f32 = 1e6;
    var s: f32 = 1.0;
    var taken: f32 = 0.0;
    var marching: bool = true;
    var looking: bool = false;
    var between: f32 = 1.0;
    while (marching || looking) {
        let d: f32 = sdf(p + l * select(t, between, looking));
        if (looking) {
            res = min(res, k * d / between);
        }
        let sampled: bool = marching && !looking;
        let here: f32 = min(res, k * d / t);
        // shadow::lowest_between.
        let y: f32 = clamp((s + d - previous) * 0.5, 0.0, s);
        let dip: f32 = k * max(max(d - y, previous - (s - y)), 0.0) / (t - y);
        looking = sampled && dip < here && y > 0.0 && y < s;
        if (looking) {
            between = t - y;
        }
        if (sampled) {
            res = here;
            let advance: f32 = clamp(d, 1e-3, shadow_longest_step(t));
            previous = d;
            s = advance;
            t = t + advance;
            taken = taken + 1.0;
        }
        marching = marching && res > 1e-3 && t < max_t && taken < 256.0;
    }
    return clamp(res, 0.0, 1.0);
}

// packet::light_visibility: light i's visibility from a hit point with normal n.
fn light_visibility(p: vec3<f32>, n: vec3<f32>, i: u32, l: vec3<f32>) -> f32 {
    if (!SHADOWS || dot(l, n) < 0.0) {
        return 1.0;
    }
    let reach: f32 = length(light_pos(i) - p);
    return soft_shadow(p + n * 2e-3, l, reach, c_shadow_k());
}

// shade::shade_material: the article's Phong model; the eye is the origin.
fn shade_material(m: Mat, p: vec3<f32>, n: vec3<f32>, occlusion: f32) -> vec3<f32> {
    if (m.kind == 0u) {
        return m.ka;
    }
    var ka: vec3<f32> = m.ka;
    var kd: vec3<f32> = m.kd;
    if (m.kind == 2u) {
        ka = (n + vec3(1.0)) * 0.5;
        kd = ka;
    }
    var colour: vec3<f32> = c_ambient() * ka * occlusion;
    let v: vec3<f32> = normalize_or_zero(-p);
    for (var i: u32 = loop_start(); i < N_LIGHTS; i = i + 1u) {
        let l: vec3<f32> = normalize_or_zero(light_pos(i) - p);
        let dot_ln: f32 = dot(l, n);
        let r: vec3<f32> = normalize_or_zero(n * (2.0 * dot_ln) - l);
        let dot_rv: f32 = dot(r, v);
        let lit: bool = dot_ln >= 0.0;
        var spec: f32 = 0.0;
        if (lit && dot_rv >= 0.0) {
            spec = select(0.0, exp(log(dot_rv) * m.shininess), dot_rv > 0.0);
        }
        var vis: f32 = 1.0;
        if (lit) {
            vis = light_visibility(p, n, i, l);
        }
        colour = colour + (kd * select(0.0, dot_ln, lit) + m.ks * spec) * light_intensity(i) * vis;
    }
    return colour;
}

// frame::heat: the steps view's ramp (black, red, yellow, white).
fn heat(x0: f32) -> vec3<f32> {
    let x: f32 = clamp(x0, 0.0, 1.0) * 3.0;
    return vec3(min(x, 1.0), clamp(x - 1.0, 0.0, 1.0), clamp(x - 2.0, 0.0, 1.0));
}

// The shown colour of a hit at p with normal n (the frame's view).
fn hit_colour(p: vec3<f32>, n: vec3<f32>, t: f32) -> vec3<f32> {
    if (VIEW == 1u) {
        return (n + vec3(1.0)) * 0.5;
    }
    if (VIEW == 2u) {
        var sum: f32 = 0.0;
        for (var i: u32 = loop_start(); i < N_LIGHTS; i = i + 1u) {
            let l: vec3<f32> = normalize_or_zero(light_pos(i) - p);
            if (dot(l, n) >= 0.0) {
                sum = sum + light_visibility(p, n, i, l);
            }
        }
        return vec3(sum / max(f32(N_LIGHTS), 1.0));
    }
    if (VIEW == 3u) {
        return c_background();
    }
    var occlusion: f32 = 1.0;
    if (AO) {
        occlusion = occlusion_at(p, n);
    }
    let id: u32 = u32(max(material_id(p), 0.0) + 0.5);
    var colour: vec3<f32> = shade_material(material(id), p, n, occlusion);
    if (FOG) {
        let fog: vec3<f32> = c_fog_colour();
        colour = fog + (colour - fog) * exp(-(t * c_fog_density()));
    }
    return colour;
}

// 1/d for a slab test, with directions within 1e-20 of parallel taken as 1e-20.
fn slab_inverse(d: f32) -> f32 {
    return 1.0 / select(d, 1e-20, abs(d) < 1e-20);
}

// Pixel (x, y), y = 0 the top row, of a frame of `res` pixels (Camera::rays and RayGen::dir).
fn render_pixel(x: f32, y: f32, res: vec2<f32>) -> Pixel {
    let tan_half: f32 = c_tan_half_fov();
    let z: f32 = res.y * 0.5 / tan_half;
    let vx: f32 = x + (0.5 - res.x * 0.5);
    let vy: f32 = (res.y * 0.5 - 0.5) - y;
    let dir: vec3<f32> = normalize_or_zero(c_cam_side() * vx + c_cam_up() * vy + c_cam_forward() * z);
    let eps_rel: f32 = c_eps_per_pixel() * (2.0 * tan_half / res.y);
    var t0: f32 = c_min_dist();
    var t1: f32 = c_max_dist();
    if (CLIP) {
        // RayClip::interval: the slabs of the scene's box.
        let inv: vec3<f32> = vec3(slab_inverse(dir.x), slab_inverse(dir.y), slab_inverse(dir.z));
        let ta: vec3<f32> = c_clip_min() * inv;
        let tb: vec3<f32> = c_clip_max() * inv;
        let lo: vec3<f32> = min(ta, tb);
        let hi: vec3<f32> = max(ta, tb);
        t0 = max(t0, max(max(lo.x, lo.y), max(lo.z, 0.0)));
        t1 = min(t1, min(hi.x, min(hi.y, hi.z)));
    }
    let m: Marched = march(dir, t0, t1, eps_rel);
    var rgb: vec3<f32> = c_background();
    if (m.hit) {
        let p: vec3<f32> = dir * m.t;
        var n: vec3<f32> = vec3(0.0);
        if (NEEDS_NORMALS) {
            // Facing the ray where hits are crossings, as shade_packet's (shade::facing:
            // reflected where it faces along the ray by less than GRAZING_NORMAL).
            let g: vec3<f32> = normal_at(p);
            let along: f32 = dot(g, dir);
            let turned: vec3<f32> = select(-g, g - dir * (2.0 * along), along < GRAZING_NORMAL);
            n = select(g, turned, REFINE && along > 0.0);
        }
        let c: vec3<f32> = hit_colour(p, n, m.t);
        if (!(is_nan(c.x) || is_nan(c.y) || is_nan(c.z))) {
            rgb = c;
        }
    }
    if (VIEW == 4u) {
        rgb = heat(m.steps / c_max_steps());
    }
    return Pixel(rgb, m.t, m.steps, m.hit);
}
