// The stiffness field as a colour-mapped, translucent surface in its plane,
// with faint iso-lines every tenth of the range. Needs scene_common.wgsl
// prepended.

struct FieldParams {
    // x: opacity; y: iso-line darkening 0..1; z: emissive share 0..1;
    // w: number of iso-line intervals.
    params: vec4<f32>,
};

@group(1) @binding(0) var lut: texture_2d<f32>;
@group(1) @binding(1) var lut_sampler: sampler;
@group(1) @binding(2) var<uniform> field: FieldParams;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    // Value normalised to the field's min..max.
    @location(2) t: f32,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) t: f32,
};

@vertex
fn vs_main(v: VertexIn) -> VsOut {
    var out: VsOut;
    out.clip = scene.clip_from_world * vec4<f32>(v.position, 1.0);
    out.world_pos = v.position;
    out.normal = v.normal;
    out.t = v.t;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let t = clamp(in.t, 0.0, 1.0);
    // Texel centres: entry 0 at t = 0, the last entry at t = 1.
    let size = f32(textureDimensions(lut).x);
    let u = (t * (size - 1.0) + 0.5) / size;
    let base = textureSampleLevel(lut, lut_sampler, vec2<f32>(u, 0.5), 0.0).rgb;
    // No specular: highlights would shift the colours away from the colour bar.
    let material = vec4<f32>(0.0, 1.0, 0.0, field.params.z);
    var c = shade(base, in.normal, in.world_pos, material);
    let levels = t * field.params.w;
    let f = fract(levels);
    let d = min(f, 1.0 - f) / max(fwidth(levels), 1e-5);
    let line = 1.0 - smoothstep(0.5, 1.5, d);
    c = c * (1.0 - field.params.y * line);
    return vec4<f32>(encode_output(c), field.params.x);
}
