// Instanced, lit meshes: plates, cylinders, rods, joints, arrows, fingertip.
// Needs scene_common.wgsl prepended. Opaque parts use vs_opaque/fs_opaque;
// translucent ones vs_translucent/fs_translucent, which add the silhouette
// opacity and the soft edge (kept out of the opaque shader, where a
// software rasteriser would pay for them on every pixel).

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

struct OpaqueOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) to_eye: vec3<f32>,
    @location(2) @interpolate(flat) key_dir: vec3<f32>,
    @location(3) @interpolate(flat) fill_dir: vec3<f32>,
    @location(4) @interpolate(flat) colour: vec4<f32>,
    @location(5) @interpolate(flat) material: vec4<f32>,
};

struct TranslucentOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) to_eye: vec3<f32>,
    @location(2) @interpolate(flat) key_dir: vec3<f32>,
    @location(3) @interpolate(flat) fill_dir: vec3<f32>,
    @location(4) @interpolate(flat) colour: vec4<f32>,
    @location(5) @interpolate(flat) material: vec4<f32>,
    @location(6) local_pos: vec3<f32>,
    @location(7) @interpolate(flat) params: vec4<f32>,
};

fn vertex(v: VertexIn, inst: InstanceIn) -> OpaqueOut {
    let world_from_model = mat4x4<f32>(inst.m0, inst.m1, inst.m2, inst.m3);
    let normal_from_model = mat3x3<f32>(inst.n0.xyz, inst.n1.xyz, inst.n2.xyz);
    let world = world_from_model * vec4<f32>(v.position, 1.0);
    let s = scene_varyings(world.xyz);
    var out: OpaqueOut;
    out.clip = scene.clip_from_world * world;
    out.normal = normal_from_model * v.normal;
    out.to_eye = s.to_eye;
    out.key_dir = s.key_dir;
    out.fill_dir = s.fill_dir;
    out.colour = inst.colour;
    out.material = inst.material;
    return out;
}

@vertex
fn vs_opaque(v: VertexIn, inst: InstanceIn) -> OpaqueOut {
    return vertex(v, inst);
}

@fragment
fn fs_opaque(in: OpaqueOut) -> @location(0) vec4<f32> {
    let c = shade(in.colour.rgb, in.normal, SceneVaryings(in.to_eye, in.key_dir, in.fill_dir), in.material);
    return vec4<f32>(encode_output(c), in.colour.a);
}

@vertex
fn vs_translucent(v: VertexIn, inst: InstanceIn) -> TranslucentOut {
    let o = vertex(v, inst);
    var out: TranslucentOut;
    out.clip = o.clip;
    out.normal = o.normal;
    out.to_eye = o.to_eye;
    out.key_dir = o.key_dir;
    out.fill_dir = o.fill_dir;
    out.colour = o.colour;
    out.material = o.material;
    out.local_pos = v.position;
    out.params = inst.params;
    return out;
}

@fragment
fn fs_translucent(in: TranslucentOut) -> @location(0) vec4<f32> {
    let c = shade(in.colour.rgb, in.normal, SceneVaryings(in.to_eye, in.key_dir, in.fill_dir), in.material);
    // Translucent parts grow opaque towards their silhouette (Fresnel-like),
    // so a volume such as the fingertip reads as solid yet shows what is inside.
    var alpha = in.colour.a;
    if (alpha < 0.999) {
        let ndv = abs(dot(normalize(in.normal), normalize(in.to_eye)));
        alpha = mix(alpha, 1.0, 0.8 * (1.0 - ndv) * (1.0 - ndv));
    }
    if (in.params.x > 0.0) {
        alpha = alpha * (1.0 - smoothstep(in.params.x, 1.0, length(in.local_pos.xy)));
    }
    return vec4<f32>(encode_output(c), alpha);
}
