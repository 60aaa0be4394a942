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

pub use backend::GpuBackend;

/// Makes `run.backend = "gpu"` available to [`colony_core::Simulation::from_config`].
pub fn register() {
    colony_core::backend::register_gpu(|p| Ok(Box::new(GpuBackend::new(p)?)));
}

/// The device the backend would use, or why there is none.
pub fn device() -> colony_core::Result<String> {
    let c = context::Ctx::get()?;
    Ok(format!(
        "{} ({:?}, {} {})",
        c.info.name, c.info.backend, c.info.driver, c.info.driver_info
    ))
}
