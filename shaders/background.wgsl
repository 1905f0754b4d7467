// Full-screen background: a vertical gradient with a soft vignette, drawn
// first with depth writes off. The vertex stage reads the uniforms and hands
// them on as flat varyings (uniform loads are slow in software fragment
// shaders).

struct Background {
    // Linear rgb at the top and bottom of the image.
    top: vec4<f32>,
    bottom: vec4<f32>,
    // x: vignette strength; yzw: unused.
    options: vec4<f32>,
};

@group(0) @binding(0) var<uniform> bg: Background;

// True when the target is not sRGB and the shader must encode.
override ENCODE_SRGB: bool = false;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) @interpolate(flat) top: vec3<f32>,
    @location(2) @interpolate(flat) bottom: vec3<f32>,
    @location(3) @interpolate(flat) vignette: f32,
};

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> VsOut {
    // One triangle covering the screen.
    let xy = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u)) * 2.0 - 1.0;
    var out: VsOut;
    out.clip = vec4<f32>(xy, 1.0, 1.0);
    out.uv = vec2<f32>(0.5 * xy.x + 0.5, 0.5 - 0.5 * xy.y);
    out.top = bg.top.rgb;
    out.bottom = bg.bottom.rgb;
    out.vignette = bg.options.x;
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
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let g = smoothstep(0.0, 1.0, in.uv.y);
    var c = mix(in.top, in.bottom, g);
    let d = in.uv - vec2<f32>(0.5, 0.45);
    c = c * (1.0 - in.vignette * dot(d, d));
    return vec4<f32>(encode(c), 1.0);
}
