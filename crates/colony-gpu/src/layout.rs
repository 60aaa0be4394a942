//! Host structs shared with the shaders, each defined once: [`host_device_struct!`] makes
//! the `#[repr(C)]` Rust struct and writes its WGSL declaration (`WGSL`) from the same field
//! list, and [`colony_shader`] puts those declarations and the force laws' WGSL (colony-core's
//! src/forces/*.wgsl) in front of colony.wgsl. A field added, removed, reordered or retyped
//! on one side is therefore on both, and the layout test below checks the offsets naga
//! computes against the Rust ones.

/// A `#[repr(C)]`, `Pod` struct of 4-byte scalars (u32, i32, f32: WGSL spells them as
/// Rust does) with its WGSL twin in the associated const `WGSL`.
macro_rules! host_device_struct {
    ($(#[$m:meta])* pub(crate) struct $name:ident as $wgsl:literal {
        $($(#[$fm:meta])* $f:ident : $t:ident),* $(,)?
    }) => {
        $(#[$m])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
        pub(crate) struct $name {
            $($(#[$fm])* pub $f: $t),*
        }
        impl $name {
            /// The WGSL declaration of this struct.
            pub const WGSL: &'static str = concat!(
                "struct ", $wgsl, " {\n",
                $("    ", stringify!($f), ": ", stringify!($t), ",\n",)*
                "}\n"
            );
            /// Field names in declaration order (for the layout test).
            #[allow(dead_code)]
            pub const FIELDS: &'static [&'static str] = &[$(stringify!($f)),*];
        }
    };
}
pub(crate) use host_device_struct;

/// The pair loop's `added_pair_force` when no pair potential is added.
pub(crate) const NO_ADDED_PAIR: &str = "fn added_pair_force(r: f32) -> f32 {\n    return 0.0;\n}\n";

/// colony.wgsl with the shared struct declarations, the force laws and `added` (the
/// definition of `fn added_pair_force(r: f32) -> f32`, [`NO_ADDED_PAIR`] by default) in
/// front of it.
pub(crate) fn colony_shader(added: &str) -> String {
    format!(
        "// generated from colony-gpu/src/buffers.rs\n{}{}\n{}// ---- added pair potentials\n{}\n{}",
        crate::buffers::Uniform::WGSL,
        crate::buffers::DevCell::WGSL,
        laws_wgsl(),
        added,
        include_str!("shaders/colony.wgsl")
    )
}

/// naga's parse and validation of a shader, with its message pointing into `src`.
pub(crate) fn validate(src: &str) -> Result<(), String> {
    use wgpu::naga;
    let m = naga::front::wgsl::parse_str(src).map_err(|e| e.emit_to_string(src))?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&m)
    .map_err(|e| e.emit_to_string(src))?;
    Ok(())
}

/// `added_pair_force` summing the WGSL twins of the pair potentials (in the order the
/// CPU sums them), each named `added_pair_<k>`; an error names the first without one.
pub(crate) fn added_pair_source(
    pots: &[std::sync::Arc<dyn colony_core::forces::PairPotential>],
) -> colony_core::Result<String> {
    if pots.is_empty() {
        return Ok(NO_ADDED_PAIR.to_string());
    }
    let mut src = String::new();
    let mut sum = String::from("0.0");
    for (k, p) in pots.iter().enumerate() {
        let name = format!("added_pair_{k}");
        let f = p.wgsl(&name).ok_or_else(|| {
            colony_core::ColonyError::Config(format!(
                "the GPU backend runs an added pair potential only with its WGSL twin: {p:?} has none (PairPotential::wgsl); use run.backend = \"cpu\""
            ))
        })?;
        src.push_str(&f);
        src.push('\n');
        sum.push_str(&format!(" + {name}(r)"));
    }
    src.push_str(&format!(
        "fn added_pair_force(r: f32) -> f32 {{\n    return {sum};\n}}\n"
    ));
    Ok(src)
}

/// The force laws' WGSL, each file beside its Rust twin in colony-core's src/forces/
/// (exported there as `WGSL_LAWS`), as the kernels and the per-law test see them.
pub(crate) fn laws_wgsl() -> String {
    colony_core::forces::WGSL_LAWS
        .iter()
        .map(|(file, src)| format!("// ---- colony-core/src/forces/{file}\n{src}\n"))
        .collect()
}

#[cfg(test)]
mod tests {
    use crate::buffers::{DevCell, Uniform};
    use std::mem::size_of;
    use wgpu::naga;

    /// Parses and validates the assembled shader (no device needed) and returns its module
    /// with naga's layout of every type.
    fn module() -> (naga::Module, naga::proc::Layouter) {
        let src = super::colony_shader(super::NO_ADDED_PAIR);
        let m = naga::front::wgsl::parse_str(&src)
            .unwrap_or_else(|e| panic!("colony.wgsl does not parse:\n{}", e.emit_to_string(&src)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&m)
        .unwrap_or_else(|e| panic!("colony.wgsl does not validate: {e:?}"));
        let mut l = naga::proc::Layouter::default();
        l.update(m.to_ctx()).expect("layout");
        (m, l)
    }

    fn check(name: &str, fields: &[&str], rust_size: usize, rust_offsets: &[usize]) {
        let (m, l) = module();
        let (h, ty) = m
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no struct {name} in the shader"));
        let naga::TypeInner::Struct { members, span } = &ty.inner else {
            panic!("{name} is not a struct");
        };
        assert_eq!(
            *span as usize, rust_size,
            "{name}: size on the device and the host"
        );
        assert_eq!(l[h].size as usize, rust_size);
        let names: Vec<&str> = members
            .iter()
            .map(|x| x.name.as_deref().unwrap_or(""))
            .collect();
        assert_eq!(names, fields, "{name}: fields");
        for (k, mem) in members.iter().enumerate() {
            assert_eq!(
                mem.offset as usize, rust_offsets[k],
                "{name}.{}: offset on the device and the host",
                fields[k]
            );
            let inner = &m.types[mem.ty].inner;
            assert!(
                matches!(inner, naga::TypeInner::Scalar(s) if s.width == 4),
                "{name}.{}: a 4-byte scalar, got {inner:?}",
                fields[k]
            );
        }
    }

    /// Offsets of a struct of 4-byte scalars in declaration order, as `repr(C)` lays them.
    fn packed(n: usize) -> Vec<usize> {
        (0..n).map(|i| 4 * i).collect()
    }

    #[test]
    fn params_on_the_device_is_the_host_uniform() {
        let n = Uniform::FIELDS.len();
        assert_eq!(size_of::<Uniform>(), 4 * n, "Uniform has padding");
        // A uniform buffer's struct must be a multiple of 16 bytes.
        assert_eq!(size_of::<Uniform>() % 16, 0, "pad Uniform to 16 bytes");
        check("Params", Uniform::FIELDS, size_of::<Uniform>(), &packed(n));
        // The Rust side's offsets, from the compiler.
        assert_eq!(std::mem::offset_of!(Uniform, relj2), 4 * (n - 3));
    }

    #[test]
    fn cell_on_the_device_is_the_host_cell() {
        let n = DevCell::FIELDS.len();
        assert_eq!(size_of::<DevCell>(), 4 * n);
        check("Cell", DevCell::FIELDS, size_of::<DevCell>(), &packed(n));
        assert_eq!(std::mem::offset_of!(DevCell, theta), 24);
    }
}
