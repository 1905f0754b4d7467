// Instanced, lit meshes: plates, cylinders, rods, joints, arrows, fingertip.
// Needs scene_common.wgsl prepended.

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

struct InstanceIn {
    // world_from_model, column by column.
    @location(2) m0: vec4<f32>,
    @location(3) m1: vec4<f32>,
    @location(4) m2: vec4<f32>,
    @location(5) m3: vec4<f32>,
    // Inverse transpose of the upper 3x3 of world_from_model, column by column.
    @location(6) n0: vec4<f32>,
    @location(7) n1: vec4<f32>,
    @location(8) n2: vec4<f32>,
    // Linear rgb and opacity.
    @location(9) colour: vec4<f32>,
    @location(10) material: vec4<f32>,
    // x: radius (model units) where the opacity starts fading out towards
    // radius 1, 0 for a hard edge; yzw: unused.
    @location(11) params: vec4<f32>,
};

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) colour: vec4<f32>,
    @location(3) material: vec4<f32>,
    @location(4) local_pos: vec3<f32>,
    @location(5) params: vec4<f32>,
};

@vertex
fn vs_main(v: VertexIn, inst: InstanceIn) -> VsOut {
    let world_from_model = mat4x4<f32>(inst.m0, inst.m1, inst.m2, inst.m3);
    let normal_from_model = mat3x3<f32>(inst.n0.xyz, inst.n1.xyz, inst.n2.xyz);
    let world = world_from_model * vec4<f32>(v.position, 1.0);
    var out: VsOut;
    out.clip = scene.clip_from_world * world;
    out.world_pos = world.xyz;
    out.normal = normal_from_model * v.normal;
    out.colour = inst.colour;
    out.material = inst.material;
    out.local_pos = v.position;
    out.params = inst.params;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let c = shade(in.colour.rgb, in.normal, in.world_pos, in.material);
    // Translucent parts grow opaque towards their silhouette (Fresnel-like),
    // so a volume such as the fingertip reads as solid yet shows what is inside.
    var alpha = in.colour.a;
    if (alpha < 0.999) {
        let ndv = abs(dot(normalize(in.normal), normalize(scene.eye_world.xyz - in.world_pos)));
        alpha = mix(alpha, 1.0, 0.8 * pow(1.0 - ndv, 2.0));
    }
    if (in.params.x > 0.0) {
        alpha = alpha * (1.0 - smoothstep(in.params.x, 1.0, length(in.local_pos.xy)));
    }
    return vec4<f32>(encode_output(c), alpha);
}
