//! One band of rows: packets generated, clipped to the scene bounds, marched, shaded, written.

use super::frame::{heat, to_byte};
use super::{Prepared, Stats, View};
use crate::camera::RayGen;
use crate::lanes::{Real, V3};
use crate::march::{CONE_TILE, CONES, MarchParams, MarchResult, cone_starts, march};
use crate::shade::{ambient_occlusion, normal, shade_material, soft_shadow};
use glam::DVec3;

/// Packet footprint in pixels for a lane type: 4×2 for eight lanes, 1×1 for one.
fn packet_shape<T: Real>() -> (usize, usize) {
    match T::LANES {
        8 => (4, 2),
        n => (n, 1),
    }
}

#[allow(clippy::too_many_arguments)]
pub(crate) fn render_band<T: Real>(
    p: &Prepared<T>,
    rays: &RayGen,
    params: &MarchParams<T>,
    view: View,
    y0: usize,
    rows: usize,
    width: usize,
    height: usize,
    rgba: &mut [u8],
    depth: &mut [f32],
    steps_out: &mut [u16],
) -> Stats {
    let (pw, ph) = packet_shape::<T>();
    let mut stats = Stats::default();
    let scene = &p.scene;
    let march_s = &scene.march;
    // Camera-relative: positions are offsets from the point the tree was compiled around.
    let origin_f64 = rays.eye - p.origin;
    let origin = V3::<T>::splat(origin_f64);
    // Pixel offsets of the lanes within a packet, and the constants of the clip, made once.
    let (lane_dx, lane_dy) = (T::from_lanes(|i| (i % pw) as f64), T::from_lanes(|i| (i / pw) as f64));
    let (min_dist, max_dist) = (T::splat(march_s.min_dist), T::splat(march_s.max_dist));
    let bg = scene.background.to_array().map(to_byte);
    let tile_w = CONES / 2 * CONE_TILE;
    let mut single_params = MarchParams::<f32>::new(march_s, rays.pixel_angle);
    single_params.bisect = params.bisect;
    for tx in (0..width).step_by(tile_w) {
        let cones = if march_s.cone {
            let (starts, evals) =
                cone_starts(&p.dist, rays, origin_f64, (tx, y0), (march_s.min_dist, march_s.max_dist));
            stats.sdf_evals += evals as u64 * T::LANES as u64;
            starts
        } else {
            [march_s.min_dist; CONES]
        };
        for py in (0..rows).step_by(ph) {
            for px in (tx..(tx + tile_w).min(width)).step_by(pw) {
                let cone_start = T::splat(cones[(py / CONE_TILE) * 4 + (px - tx) / CONE_TILE]);
                let inside = |i: usize| px + i % pw < width && py + i / pw < rows && y0 + py + i / pw < height;
                let full = px + pw <= width && py + ph <= rows && y0 + py + ph <= height;
                let dir = rays.packet_dirs::<T>((px as f64, (y0 + py) as f64), lane_dx, lane_dy);
                // Clip each lane's ray to the scene bounds; lanes that miss the box never march.
                let valid = if full {
                    T::mask_splat(true)
                } else {
                    T::from_lanes(|i| if inside(i) { 1.0 } else { 0.0 }).gt(T::splat(0.5))
                };
                let (b0, b1) = if march_s.bounds {
                    p.bounds.ray_interval_lanes(origin_f64, &dir)
                } else {
                    (T::zero(), T::splat(f64::INFINITY))
                };
                let (lt0, lt1) = (b0.max(min_dist).max(cone_start), b1.min(max_dist));
                let active = valid & lt0.lt(lt1);
                if !T::any(active) && view != View::Steps {
                    // The whole packet misses the scene's bounds: background, nothing else to do.
                    for i in (0..T::LANES).filter(|&i| inside(i)) {
                        let idx = (py + i / pw) * width + px + i % pw;
                        stats.rays += 1;
                        depth[idx] = f32::INFINITY;
                        steps_out[idx] = 0;
                        rgba[idx * 4..idx * 4 + 4].copy_from_slice(&[bg[0], bg[1], bg[2], 255]);
                    }
                    continue;
                }
                let mut res = march(&p.dist, &origin, &dir, lt0, lt1, active, params);
                if T::any(res.pending) {
                    finish_lanes(p, &mut res, origin_f64, &dir, lt1, &single_params, &mut stats);
                }
                stats.sdf_evals += res.evals as u64 * T::LANES as u64;
                stats.lane_slots += res.evals as u64 * T::LANES as u64;
                let hit = res.hit;
                let mut colour = V3::<T>::splat(scene.background);
                let mut nrm = V3::<T>::splat(DVec3::ZERO);
                if T::any(hit) {
                    let pos = origin + dir * res.t;
                    if p.needs_normals || view == View::Normals {
                        let (n, e) = normal(&p.dist, pos, march_s.normal_epsilon, march_s.normals);
                        nrm = n;
                        stats.sdf_evals += e as u64 * T::LANES as u64;
                    }
                    if view == View::Color {
                        let shaded = shade(p, pos, nrm, origin, hit, &mut stats);
                        colour = V3::select(hit, shaded, colour);
                    }
                }
                // Everything per lane is computed packet-wide first; the loop only stores.
                let (hit_bits, exhausted_bits) = (T::bitmask(hit), T::bitmask(res.exhausted));
                let shown = match view {
                    View::Color => colour,
                    View::Normals => V3::select(hit, (nrm + V3::splat(DVec3::ONE)) * T::splat(0.5), colour),
                    View::Depth => {
                        let g = T::one() - res.t * T::splat(1.0 / march_s.max_dist);
                        V3::select(hit, V3::new(g, g, g), colour)
                    }
                    View::Steps => colour,
                };
                let nan_bits = T::bitmask(shown.x.is_nan() | shown.y.is_nan() | shown.z.is_nan());
                let byte = |c: T| (c.clamp(T::zero(), T::one()) * T::splat(255.0) + T::splat(0.5)).floor();
                let (r8, g8, b8) = (byte(shown.x), byte(shown.y), byte(shown.z));
                for i in (0..T::LANES).filter(|&i| inside(i)) {
                    let idx = (py + i / pw) * width + px + i % pw;
                    let is_hit = hit_bits >> i & 1 == 1;
                    let s = res.steps.lane(i);
                    stats.rays += 1;
                    stats.steps += s as u64;
                    stats.hits += is_hit as u64;
                    stats.exhausted += (exhausted_bits >> i & 1) as u64;
                    depth[idx] = if is_hit { res.t.lane(i) as f32 } else { f32::INFINITY };
                    steps_out[idx] = s.min(u16::MAX as f64) as u16;
                    let px_rgb = if view == View::Steps {
                        heat(s / march_s.max_steps as f64).map(to_byte)
                    } else if nan_bits >> i & 1 == 1 {
                        stats.nan_pixels += 1;
                        bg
                    } else {
                        [r8.lane(i) as u8, g8.lane(i) as u8, b8.lane(i) as u8]
                    };
                    rgba[idx * 4..idx * 4 + 4].copy_from_slice(&[px_rgb[0], px_rgb[1], px_rgb[2], 255]);
                }
            }
        }
    }
    stats
}

/// Finishes the lanes a packet handed back, one f32 lane at a time with the same settings and
/// the steps they have left, and merges the outcome into the packet's result.
fn finish_lanes<T: Real>(
    p: &Prepared<T>,
    res: &mut MarchResult<T>,
    origin: DVec3,
    dir: &V3<T>,
    t1: T,
    params: &MarchParams<f32>,
    stats: &mut Stats,
) {
    let Some(single) = &p.single else { return };
    let mut t: [f64; 8] = std::array::from_fn(|i| if i < T::LANES { res.t.lane(i) } else { 0.0 });
    let mut steps: [f64; 8] = std::array::from_fn(|i| if i < T::LANES { res.steps.lane(i) } else { 0.0 });
    let (mut hit, mut exhausted) = (T::bitmask(res.hit), T::bitmask(res.exhausted));
    let pending = T::bitmask(res.pending);
    let o = V3::<f32>::splat(origin);
    for i in (0..T::LANES).filter(|&i| pending >> i & 1 == 1) {
        let d = dir.lane(i);
        let mut m = *params;
        m.max_steps = m.max_steps.saturating_sub(steps[i] as u32).max(1);
        let r =
            march(single, &o, &V3::new(d.x as f32, d.y as f32, d.z as f32), t[i] as f32, t1.lane(i) as f32, true, &m);
        stats.sdf_evals += r.evals as u64;
        stats.lane_slots += r.evals as u64;
        t[i] = r.t as f64;
        steps[i] += r.steps as f64;
        hit |= (r.hit as u32) << i;
        exhausted |= (r.exhausted as u32) << i;
    }
    let mask = |bits: u32| T::from_lanes(|i| (bits >> i & 1) as f64).gt(T::splat(0.5));
    res.t = T::from_lanes(|i| t[i]);
    res.steps = T::from_lanes(|i| steps[i]);
    res.hit = mask(hit);
    res.exhausted = mask(exhausted);
    res.pending = mask(0);
}

/// Shades the hit lanes of a packet: material lookup, then each material present in the packet.
fn shade<T: Real>(p: &Prepared<T>, pos: V3<T>, n: V3<T>, eye: V3<T>, hit: T::Mask, stats: &mut Stats) -> V3<T> {
    let lighting = &p.lighting;
    let lanes = T::LANES as u64;
    let ids = p.materials.as_ref().map(|m| {
        stats.sdf_evals += lanes;
        m(&pos).1
    });
    let occlusion = match lighting.ao {
        Some(strength) => {
            let (o, e) = ambient_occlusion(&p.dist, pos, n, strength);
            stats.sdf_evals += e as u64 * lanes;
            o
        }
        None => T::one(),
    };
    let mut shadow = |i: usize, l: &V3<T>| -> T {
        let Some(k) = lighting.shadows else { return T::one() };
        let to_light = V3::<T>::splat(lighting.lights[i].pos) - pos;
        let start = pos + n * T::splat(2e-3);
        let (v, e) = soft_shadow(&p.dist, start, *l, to_light.length(), k, hit);
        stats.sdf_evals += e as u64 * lanes;
        v
    };
    let mut colour = V3::<T>::splat(DVec3::ZERO);
    for (id, m) in p.table.materials.iter().enumerate() {
        let mask = match ids {
            Some(ids) => hit & (ids - T::splat(id as f64)).abs().lt(T::splat(0.5)),
            None if id == 0 => hit,
            None => continue,
        };
        if T::any(mask) {
            let c = shade_material(m, lighting, pos, n, eye, occlusion, &mut shadow);
            colour = V3::select(mask, c, colour);
        }
    }
    colour
}
