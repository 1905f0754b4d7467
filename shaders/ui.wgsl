// The app's lean egui painter: 2D triangles in egui's point space, colours
// and textures gamma-encoded, premultiplied alpha, into a non-sRGB target.
// Two fragment entry points instead of a branch (a software rasteriser such
// as llvmpipe runs both sides of a branch for every fragment): fs_textured
// samples the texture, fs_solid is for triangles egui fills with the font
// atlas's white texel, where sampling would multiply by exactly 1.

struct Locals {
    screen_size_points: vec2<f32>,
    _pad: vec2<f32>,
};

@group(0) @binding(0) var<uniform> locals: Locals;
@group(1) @binding(0) var tex: texture_2d<f32>;
@group(1) @binding(1) var samp: sampler;

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) colour: vec4<f32>,
};

@vertex
fn vs_main(@location(0) pos: vec2<f32>, @location(1) uv: vec2<f32>, @location(2) colour: vec4<f32>) -> VsOut {
    var out: VsOut;
    out.position = vec4<f32>(
        2.0 * pos.x / locals.screen_size_points.x - 1.0,
        1.0 - 2.0 * pos.y / locals.screen_size_points.y,
        0.0,
        1.0,
    );
    out.uv = uv;
    out.colour = colour;
    return out;
}

@fragment
fn fs_textured(in: VsOut) -> @location(0) vec4<f32> {
    return in.colour * textureSample(tex, samp, in.uv);
}

@fragment
fn fs_solid(in: VsOut) -> @location(0) vec4<f32> {
    return in.colour;
}
