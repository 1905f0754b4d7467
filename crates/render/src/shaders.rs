//! The WGSL sources in `shaders/` at the workspace root, embedded at build time.

/// Scene uniforms and lighting shared by the mesh and field shaders.
pub const SCENE_COMMON_WGSL: &str = include_str!("../../../shaders/scene_common.wgsl");

/// Instanced lit meshes (`scene_common.wgsl` prepended).
pub const MESH_WGSL: &str = concat!(
    include_str!("../../../shaders/scene_common.wgsl"),
    include_str!("../../../shaders/mesh.wgsl")
);

/// The colour-mapped field surface (`scene_common.wgsl` prepended).
pub const FIELD_WGSL: &str = concat!(
    include_str!("../../../shaders/scene_common.wgsl"),
    include_str!("../../../shaders/field.wgsl")
);

/// The background gradient.
pub const BACKGROUND_WGSL: &str = include_str!("../../../shaders/background.wgsl");

/// The 2D overlay: panels, text, colour bar.
pub const OVERLAY_WGSL: &str = include_str!("../../../shaders/overlay.wgsl");

/// The desktop app's lean egui painter (2D textured and solid triangles).
/// It lives here so that every WGSL file of the project is validated by the
/// same naga test; the render crate itself does not use it.
pub const UI_WGSL: &str = include_str!("../../../shaders/ui.wgsl");

/// Every complete shader module, by name.
pub const ALL: [(&str, &str); 5] = [
    ("mesh", MESH_WGSL),
    ("field", FIELD_WGSL),
    ("background", BACKGROUND_WGSL),
    ("overlay", OVERLAY_WGSL),
    ("ui", UI_WGSL),
];

/// Creates a shader module from WGSL source.
pub fn module(device: &wgpu::Device, label: &str, source: &str) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
}

/// Test helpers: parse and validate with naga, read struct layouts.
#[cfg(test)]
pub(crate) mod check {
    /// Parses and validates `source`, panicking with naga's report on error.
    pub fn validated(name: &str, source: &str) -> (naga::Module, naga::valid::ModuleInfo) {
        let module = naga::front::wgsl::parse_str(source).unwrap_or_else(|e| {
            panic!("{name}.wgsl does not parse:\n{}", e.emit_to_string(source))
        });
        let info = naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
        .validate(&module)
        .unwrap_or_else(|e| {
            panic!(
                "{name}.wgsl does not validate:\n{}",
                e.emit_to_string(source)
            )
        });
        (module, info)
    }

    /// Size in bytes of the WGSL struct `struct_name`, as naga lays it out.
    pub fn struct_size(source: &str, struct_name: &str) -> u32 {
        let (module, _) = validated(struct_name, source);
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(module.to_ctx()).expect("layout");
        let (handle, _) = module
            .types
            .iter()
            .find(|(_, ty)| ty.name.as_deref() == Some(struct_name))
            .unwrap_or_else(|| panic!("no struct {struct_name} in the shader"));
        layouter[handle].size
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shader_parses_and_validates() {
        for (name, source) in ALL {
            let (module, _) = check::validated(name, source);
            let stages: Vec<_> = module.entry_points.iter().map(|e| e.stage).collect();
            assert!(
                stages.contains(&naga::ShaderStage::Vertex),
                "{name}: no vertex entry point"
            );
            assert!(
                stages.contains(&naga::ShaderStage::Fragment),
                "{name}: no fragment entry point"
            );
        }
        // The shared part alone is valid WGSL too.
        check::validated("scene_common", SCENE_COMMON_WGSL);
    }

    #[test]
    fn every_wgsl_file_in_the_shader_folder_is_used() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../shaders");
        let entries = std::fs::read_dir(dir).expect("shaders folder");
        for entry in entries.flatten() {
            let path = entry.path();
            if path.extension().is_some_and(|e| e == "wgsl") {
                let text = std::fs::read_to_string(&path).expect("read");
                assert!(
                    ALL.iter().any(|(_, src)| src.contains(&text)),
                    "{} is not embedded by shaders.rs",
                    path.display()
                );
            }
        }
    }
}
