// Shared by mesh.wgsl and field.wgsl (prepended to both): the per-frame scene
// uniforms and the lighting model. Colours are linear; the key light is a
// warm sun from the upper left, the fill a cool sky light from the right,
// plus a sky/ground hemisphere and a blurred environment reflection for metals.
//
// Cheap on software rasterisers (llvmpipe): there, every uniform load in a
// fragment shader costs about as much as the rest of a simple shader, and
// both sides of every branch run. So fragment stages read no uniforms: the
// vertex stage hands them the eye vector and the light directions as
// varyings, the fixed light colours and the output encoding are
// pipeline-overridable constants (set by `pipelines::scene`, folded away by
// the compiler), and small integer powers are products.

struct Scene {
    clip_from_world: mat4x4<f32>,
    // xyz: eye position (world, m).
    eye_world: vec4<f32>,
    // xyz: unit vector towards the key light; w: unused.
    key_dir: vec4<f32>,
    // xyz: unit vector towards the fill light; w: unused.
    fill_dir: vec4<f32>,
};

@group(0) @binding(0) var<uniform> scene: Scene;

// True when the target is not sRGB and the shader must encode.
override ENCODE_SRGB: bool = false;
// Key light colour times intensity (linear).
override KEY_R: f32 = 1.0;
override KEY_G: f32 = 1.0;
override KEY_B: f32 = 1.0;
// Fill light colour times intensity (linear).
override FILL_R: f32 = 0.2;
override FILL_G: f32 = 0.2;
override FILL_B: f32 = 0.2;
// Ambient from above (linear).
override SKY_R: f32 = 0.4;
override SKY_G: f32 = 0.4;
override SKY_B: f32 = 0.4;
// Ambient from below (linear).
override GROUND_R: f32 = 0.2;
override GROUND_G: f32 = 0.2;
override GROUND_B: f32 = 0.2;

// What the fragment stage needs of the scene, per vertex: the vector from the
// surface to the eye (linear in the position, so it interpolates exactly) and
// the two light directions (the same for every vertex, so flat).
struct SceneVaryings {
    to_eye: vec3<f32>,
    key_dir: vec3<f32>,
    fill_dir: vec3<f32>,
};

fn scene_varyings(world_pos: vec3<f32>) -> SceneVaryings {
    return SceneVaryings(scene.eye_world.xyz - world_pos, scene.key_dir.xyz, scene.fill_dir.xyz);
}

fn key_colour() -> vec3<f32> {
    return vec3<f32>(KEY_R, KEY_G, KEY_B);
}

fn fill_colour() -> vec3<f32> {
    return vec3<f32>(FILL_R, FILL_G, FILL_B);
}

fn sky_colour() -> vec3<f32> {
    return vec3<f32>(SKY_R, SKY_G, SKY_B);
}

fn ground_colour() -> vec3<f32> {
    return vec3<f32>(GROUND_R, GROUND_G, GROUND_B);
}

// The unit normal facing the viewer (two-sided: a surface seen from behind is
// lit like its front) and the unit vector towards the eye.
struct Facing {
    n: vec3<f32>,
    v: vec3<f32>,
};

fn facing(normal_in: vec3<f32>, to_eye: vec3<f32>) -> Facing {
    let v = normalize(to_eye);
    let n = normalize(normal_in);
    return Facing(select(n, -n, dot(n, v) < 0.0), v);
}

// Light arriving at a surface facing `f`: hemisphere ambient plus key and
// fill diffuse (to be multiplied by the base colour), and the rim light.
struct Diffuse {
    light: vec3<f32>,
    rim: vec3<f32>,
};

fn diffuse(f: Facing, key_dir: vec3<f32>, fill_dir: vec3<f32>) -> Diffuse {
    let diffuse_key = max(dot(f.n, key_dir), 0.0);
    let diffuse_fill = max(dot(f.n, fill_dir), 0.0);
    let hemi = mix(ground_colour(), sky_colour(), 0.5 + 0.5 * f.n.z);
    let edge = 1.0 - max(dot(f.n, f.v), 0.0);
    return Diffuse(
        hemi + diffuse_key * key_colour() + diffuse_fill * fill_colour(),
        edge * edge * edge * 0.12 * sky_colour(),
    );
}

// material: x metalness 0..1, y shininess exponent, z specular strength,
// w emissive 0..1 (1 = unlit base colour).
fn shade(base: vec3<f32>, normal_in: vec3<f32>, s: SceneVaryings, material: vec4<f32>) -> vec3<f32> {
    let f = facing(normal_in, s.to_eye);
    let d = diffuse(f, s.key_dir, s.fill_dir);
    let metal = clamp(material.x, 0.0, 1.0);
    let l = s.key_dir;
    let h = normalize(l + f.v);
    let spec = pow(max(dot(f.n, h), 0.0), max(material.y, 1.0)) * material.z;
    // Metals reflect a blurred sky-to-floor gradient with a soft highlight
    // where the key light would be mirrored.
    let r = reflect(-f.v, f.n);
    let m1 = max(dot(r, l), 0.0);
    let m4 = (m1 * m1) * (m1 * m1);
    let env = mix(ground_colour() * 1.2, sky_colour() * 2.2, smoothstep(-0.35, 0.55, r.z))
        + key_colour() * 0.6 * (m4 * m4 * m4);
    let lit = mix(base * d.light, base * env, metal) + spec * key_colour() + d.rim;
    return mix(lit, base, clamp(material.w, 0.0, 1.0));
}

// Linear to sRGB encoding, used when the target format does not encode.
fn encode_output(c: vec3<f32>) -> vec3<f32> {
    if (!ENCODE_SRGB) {
        return c;
    }
    let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    let lo = x * 12.92;
    let hi = 1.055 * pow(x, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, lo, x <= vec3<f32>(0.0031308));
}
