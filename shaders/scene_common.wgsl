// Shared by mesh.wgsl and field.wgsl (prepended to both): the per-frame scene
// uniforms and the lighting model. Colours are linear; the key light is a
// warm sun from the upper left, the fill a cool sky light from the right,
// plus a sky/ground hemisphere and a blurred environment reflection for metals.

struct Scene {
    clip_from_world: mat4x4<f32>,
    // xyz: eye position (world, m).
    eye_world: vec4<f32>,
    // xyz: unit vector towards the key light; w: unused.
    key_dir: vec4<f32>,
    // rgb: key light colour times intensity.
    key_colour: vec4<f32>,
    // xyz: unit vector towards the fill light.
    fill_dir: vec4<f32>,
    // rgb: fill light colour times intensity.
    fill_colour: vec4<f32>,
    // rgb: ambient from above.
    sky_colour: vec4<f32>,
    // rgb: ambient from below.
    ground_colour: vec4<f32>,
    // x: 1 when the target is not sRGB and the shader must encode; yzw: unused.
    options: vec4<f32>,
};

@group(0) @binding(0) var<uniform> scene: Scene;

// material: x metalness 0..1, y shininess exponent, z specular strength,
// w emissive 0..1 (1 = unlit base colour).
fn shade(base: vec3<f32>, normal_in: vec3<f32>, world_pos: vec3<f32>, material: vec4<f32>) -> vec3<f32> {
    let v = normalize(scene.eye_world.xyz - world_pos);
    var n = normalize(normal_in);
    // Two-sided: a surface seen from behind is lit like its front.
    if (dot(n, v) < 0.0) {
        n = -n;
    }
    let metal = clamp(material.x, 0.0, 1.0);
    let l = scene.key_dir.xyz;
    let diffuse_key = max(dot(n, l), 0.0);
    let diffuse_fill = max(dot(n, scene.fill_dir.xyz), 0.0);
    let hemi = mix(scene.ground_colour.rgb, scene.sky_colour.rgb, 0.5 + 0.5 * n.z);
    let h = normalize(l + v);
    let spec = pow(max(dot(n, h), 0.0), max(material.y, 1.0)) * material.z;

    let lit_diffuse = base * (hemi + diffuse_key * scene.key_colour.rgb + diffuse_fill * scene.fill_colour.rgb);
    // Metals reflect a blurred sky-to-floor gradient with a soft highlight
    // where the key light would be mirrored.
    let r = reflect(-v, n);
    let env = mix(scene.ground_colour.rgb * 1.2, scene.sky_colour.rgb * 2.2, smoothstep(-0.35, 0.55, r.z))
        + scene.key_colour.rgb * 0.6 * pow(max(dot(r, l), 0.0), 12.0);
    let lit_metal = base * env;
    let rim = pow(1.0 - max(dot(n, v), 0.0), 3.0) * 0.12 * scene.sky_colour.rgb;
    let lit = mix(lit_diffuse, lit_metal, metal) + spec * scene.key_colour.rgb + rim;
    return mix(lit, base, clamp(material.w, 0.0, 1.0));
}

// Linear to sRGB encoding, used when the target format does not encode.
fn encode_output(c: vec3<f32>) -> vec3<f32> {
    if (scene.options.x < 0.5) {
        return c;
    }
    let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    let lo = x * 12.92;
    let hi = 1.055 * pow(x, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, x <= vec3<f32>(0.0031308));
}
