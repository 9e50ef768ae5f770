// The compute entry point: one invocation a pixel, colour packed as RGBA8, depth (infinite for
// misses) and steps beside it.

@group(0) @binding(1) var<storage, read_write> colour_out: array<u32>;
@group(0) @binding(2) var<storage, read_write> depth_out: array<f32>;
@group(0) @binding(3) var<storage, read_write> steps_out: array<u32>;

// frame::to_byte: a channel in [0, 1] rounded to 8 bits.
fn to_byte(c: f32) -> u32 {
    return u32(floor(clamp(c, 0.0, 1.0) * 255.0 + 0.5));
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size: vec2<u32> = frame_size();
    if (id.x >= size.x || id.y >= size.y) {
        return;
    }
    let px: Pixel = render_pixel(f32(id.x), f32(id.y), vec2(f32(size.x), f32(size.y)));
    let i: u32 = id.y * size.x + id.x;
    colour_out[i] = to_byte(px.rgb.x) | (to_byte(px.rgb.y) << 8u) | (to_byte(px.rgb.z) << 16u) | 0xff000000u;
    depth_out[i] = select(bitcast<f32>(0x7f800000u), px.t, px.hit);
    steps_out[i] = u32(px.steps);
}
