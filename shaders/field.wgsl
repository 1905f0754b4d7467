// The stiffness field as a colour-mapped relief with a contour line at every
// just-noticeable difference (15 % steps of K, the colour bar's ticks). Needs scene_common.wgsl
// prepended. The visible sheet and its faint hidden parts are two pipelines
// of this shader with different constants (`FieldParams` in field.rs).
// The mesh is as coarse as the sheet's size on screen allows; the value (and
// so the colour and the iso-lines) is interpolated from every grid sample.

@group(1) @binding(0) var lut: texture_2d<f32>;
@group(1) @binding(1) var lut_sampler: sampler;
// Per grid sample, one texel: the normalised value (r) and the JND level
// ln(K / K_min) / ln 1.15 (g).
@group(1) @binding(2) var values: texture_2d<f32>;

// Opacity.
override FIELD_OPACITY: f32 = 1.0;
// Contour-line darkening 0..1.
override FIELD_LINE_DARKENING: f32 = 0.0;
// Emissive share 0..1.
override FIELD_EMISSIVE: f32 = 0.0;
// Contour lines per JND level (1: one line at every whole level).
override FIELD_LINE_INTERVALS: f32 = 1.0;
// Entries of the colour-map look-up texture.
override LUT_SIZE: f32 = 256.0;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    // Grid coordinates of the sample.
    @location(3) grid: vec2<f32>,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    // Where on the grid the fragment lies (samples): the mesh may use only
    // every few samples, the value comes from all of them (`value_at`).
    @location(0) grid: vec2<f32>,
    // Diffuse light and rim light at the vertex (see `diffuse`). Lit per
    // vertex: the sheet is mostly emissive and its normals vary slowly, and
    // per-vertex light spares the fragment stage (and the setup of every
    // triangle) the normal and eye vectors.
    @location(1) light: vec3<f32>,
    @location(2) rim: vec3<f32>,
    // The last cell of the grid (samples - 2 in each direction).
    @location(3) @interpolate(flat) last_cell: vec2<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VsOut {
    let s = scene_varyings(v.position);
    let d = diffuse(facing(v.normal, s.to_eye), s.key_dir, s.fill_dir);
    var out: VsOut;
    out.clip = scene.clip_from_world * vec4<f32>(v.position, 1.0);
    out.grid = v.grid;
    out.light = d.light;
    out.rim = d.rim;
    out.last_cell = vec2<f32>(textureDimensions(values)) - 2.0;
    return out;
}

// The value at grid position `g`, interpolated over the triangle of the full
// grid that contains it, exactly as a mesh through every sample would
// (cells split along their (0, 0)-(1, 1) diagonal, see field_mesh.rs).
fn value_at(g: vec2<f32>, last_cell: vec2<f32>) -> vec2<f32> {
    let cell = clamp(floor(g), vec2<f32>(0.0), max(last_cell, vec2<f32>(0.0)));
    let f = clamp(g - cell, vec2<f32>(0.0), vec2<f32>(1.0));
    let c = vec2<i32>(cell);
    let lower = f.x >= f.y;
    let t00 = textureLoad(values, c, 0).rg;
    let t11 = textureLoad(values, c + vec2<i32>(1, 1), 0).rg;
    // (1, 0) for the lower triangle, (0, 1) for the upper one.
    let side = textureLoad(values, c + select(vec2<i32>(0, 1), vec2<i32>(1, 0), lower), 0).rg;
    let a = select(f.y, f.x, lower);
    let b = select(f.x, f.y, lower);
    return t00 + a * (side - t00) + b * (t11 - side);
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let value = value_at(in.grid, in.last_cell);
    let t = clamp(value.x, 0.0, 1.0);
    // Texel centres: entry 0 at t = 0, the last entry at t = 1.
    let u = (t * (LUT_SIZE - 1.0) + 0.5) / LUT_SIZE;
    let base = textureSampleLevel(lut, lut_sampler, vec2<f32>(u, 0.5), 0.0).rgb;
    // No specular: highlights would shift the colours away from the colour bar.
    var c = mix(base * in.light + in.rim, base, clamp(FIELD_EMISSIVE, 0.0, 1.0));
    let levels = value.y * FIELD_LINE_INTERVALS;
    let f = fract(levels);
    let d = min(f, 1.0 - f) / max(fwidth(levels), 1e-5);
    let line = 1.0 - smoothstep(0.5, 1.5, d);
    c = c * (1.0 - FIELD_LINE_DARKENING * line);
    return vec4<f32>(encode_output(c), FIELD_OPACITY);
}
