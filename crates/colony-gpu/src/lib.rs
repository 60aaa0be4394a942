//! `colony-gpu`: the GPU backend of colony. The whole DPD-VV step of the model runs in
//! WGSL compute shaders through wgpu on Vulkan: any NVIDIA, AMD or Intel GPU, or
//! Mesa's CPU driver lavapipe, on which the test suite checks every kernel.
//!
//! ```no_run
//! colony_gpu::register();
//! let mut cfg = colony_core::Config::default();
//! cfg.run.backend = colony_core::config::BackendKind::Gpu;
//! let mut sim = colony_core::Simulation::from_config(&cfg).unwrap();
//! sim.advance(1000).unwrap();
//! ```

mod backend;
mod buffers;
mod context;
mod layout;
pub mod philox;
#[doc(hidden)]
pub mod testing;

pub use backend::GpuBackend;

/// Makes `run.backend = "gpu"` available to [`colony_core::Simulation::from_config`].
pub fn register() {
    colony_core::backend::register_gpu(|p| Ok(Box::new(GpuBackend::new(p)?)));
}

pub use colony_core::backend::Device as Adapter;

/// The device the backend would use, or why there is none.
pub fn device() -> colony_core::Result<String> {
    Ok(adapter()?.describe())
}

/// The adapter the backend would use (name, driver, whether it is a CPU implementation).
pub fn adapter() -> colony_core::Result<Adapter> {
    Ok(context::Ctx::get()?.adapter())
}

/// Where `XDG_RUNTIME_DIR` is unset, sets it to a private directory (mode 0700) under the
/// temporary directory and returns it: Mesa's Vulkan drivers print
/// "XDG_RUNTIME_DIR is invalid or not set" several times per process otherwise. None
/// when it was set already (or no directory could be made).
///
/// # Safety
///
/// Changes the process environment: call it before any other thread runs (at the start
/// of `main`), as no other thread may read or write the environment meanwhile.
pub unsafe fn ensure_runtime_dir() -> Option<std::path::PathBuf> {
    if std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|v| !v.is_empty()) {
        return None;
    }
    let dir = private_dir()?;
    // SAFETY: the caller guarantees that no other thread touches the environment.
    unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
    Some(dir)
}

/// `$TMPDIR/colony-runtime-$USER`, made with mode 0700 and checked to be ours and closed to
/// others.
#[cfg(unix)]
fn private_dir() -> Option<std::path::PathBuf> {
    use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
    let user = std::env::var("USER").unwrap_or_else(|_| "user".into());
    let dir = std::env::temp_dir().join(format!("colony-runtime-{user}"));
    let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
    let m = std::fs::symlink_metadata(&dir).ok()?;
    // A file made inside is ours: the directory must have the same owner.
    let probe = dir.join(format!(".owner-{}", std::process::id()));
    std::fs::write(&probe, b"").ok()?;
    let me = std::fs::metadata(&probe).map(|p| p.uid());
    let _ = std::fs::remove_file(&probe);
    (m.is_dir() && me.ok()? == m.uid() && m.permissions().mode() & 0o077 == 0).then_some(dir)
}

#[cfg(not(unix))]
fn private_dir() -> Option<std::path::PathBuf> {
    None
}
