// Full-screen background: a vertical gradient with a soft vignette, drawn
// first with depth writes off.

struct Background {
    // Linear rgb at the top and bottom of the image.
    top: vec4<f32>,
    bottom: vec4<f32>,
    // x: 1 when the shader must encode sRGB; y: vignette strength.
    options: vec4<f32>,
};

@group(0) @binding(0) var<uniform> bg: Background;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> VsOut {
    // One triangle covering the screen.
    let xy = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u)) * 2.0 - 1.0;
    var out: VsOut;
    out.clip = vec4<f32>(xy, 1.0, 1.0);
    out.uv = vec2<f32>(0.5 * xy.x + 0.5, 0.5 - 0.5 * xy.y);
    return out;
}

fn encode(c: vec3<f32>) -> vec3<f32> {
    if (bg.options.x < 0.5) {
        return c;
    }
    let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    return select(1.055 * pow(x, vec3<f32>(1.0 / 2.4)) - 0.055, x * 12.92, x <= vec3<f32>(0.0031308));
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let g = smoothstep(0.0, 1.0, in.uv.y);
    var c = mix(bg.top.rgb, bg.bottom.rgb, g);
    let d = in.uv - vec2<f32>(0.5, 0.45);
    c = c * (1.0 - bg.options.y * dot(d, d));
    return vec4<f32>(encode(c), 1.0);
}
