// 2D overlay in pixels: solid panels, text from the glyph atlas, and the
// colour bar from the colour-map look-up texture, the map inset's image. One
// fragment entry point per kind of quad (fs_solid, fs_text, fs_colour_map,
// fs_image): the overlay is drawn
// in runs of one kind, so no pixel pays for the texture reads of another.

struct Overlay {
    // xy: viewport size (px); zw: unused.
    viewport: vec4<f32>,
};

@group(0) @binding(0) var<uniform> overlay: Overlay;
@group(0) @binding(1) var atlas: texture_2d<f32>;
@group(0) @binding(2) var atlas_sampler: sampler;
@group(0) @binding(3) var lut: texture_2d<f32>;
@group(0) @binding(4) var lut_sampler: sampler;
// The map inset's image (heat map and contours, sRGB texels).
@group(0) @binding(5) var map_image: texture_2d<f32>;
@group(0) @binding(6) var map_sampler: sampler;

// True when the target is not sRGB and the shader must encode.
override ENCODE_SRGB: bool = false;
// Entries of the colour-map look-up texture.
override LUT_SIZE: f32 = 256.0;

struct VertexIn {
    @location(0) pos_px: vec2<f32>,
    @location(1) uv: vec2<f32>,
    // Linear rgb and opacity.
    @location(2) colour: vec4<f32>,
    // 0: solid colour; 1: text (atlas coverage times colour);
    // 2: colour map at uv.x, times colour; 3: the map image at uv.
    @location(3) mode: f32,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) @interpolate(flat) colour: vec4<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VsOut {
    let ndc = vec2<f32>(
        2.0 * v.pos_px.x / overlay.viewport.x - 1.0,
        1.0 - 2.0 * v.pos_px.y / overlay.viewport.y,
    );
    var out: VsOut;
    out.clip = vec4<f32>(ndc, 0.0, 1.0);
    out.uv = v.uv;
    out.colour = v.colour;
    return out;
}

fn encode(c: vec3<f32>) -> vec3<f32> {
    if (!ENCODE_SRGB) {
        return c;
    }
    let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    return select(1.055 * pow(x, vec3<f32>(1.0 / 2.4)) - 0.055, x * 12.92, x <= vec3<f32>(0.0031308));
}

@fragment
fn fs_solid(in: VsOut) -> @location(0) vec4<f32> {
    return vec4<f32>(encode(in.colour.rgb), in.colour.a);
}

@fragment
fn fs_text(in: VsOut) -> @location(0) vec4<f32> {
    let coverage = textureSampleLevel(atlas, atlas_sampler, in.uv, 0.0).r;
    return vec4<f32>(encode(in.colour.rgb), in.colour.a * coverage);
}

@fragment
fn fs_colour_map(in: VsOut) -> @location(0) vec4<f32> {
    let u = (clamp(in.uv.x, 0.0, 1.0) * (LUT_SIZE - 1.0) + 0.5) / LUT_SIZE;
    let mapped = textureSampleLevel(lut, lut_sampler, vec2<f32>(u, 0.5), 0.0).rgb;
    return vec4<f32>(encode(mapped * in.colour.rgb), in.colour.a);
}

@fragment
fn fs_image(in: VsOut) -> @location(0) vec4<f32> {
    let texel = textureSampleLevel(map_image, map_sampler, in.uv, 0.0);
    return vec4<f32>(encode(texel.rgb * in.colour.rgb), texel.a * in.colour.a);
}
