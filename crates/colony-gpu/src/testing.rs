//! Hooks for the crate's own tests (tests/laws.rs): the force laws' WGSL and a way to run
//! a small compute shader on the backend's device. Not part of the API.

use colony_core::{ColonyError, Result};

/// The force laws' WGSL as the kernels see it (colony-core's src/forces/*.wgsl).
pub fn laws_wgsl() -> String {
    crate::layout::laws_wgsl()
}

/// Runs `entry` of `src` on the backend's device over `invocations` threads (the entry
/// must be `@workgroup_size(64)` and guard its index) with `input` bound at
/// `@group(0) @binding(0) var<storage, read>` and `n_out` f32 at `@binding(1)
/// var<storage, read_write>` (zeroed), and returns those. An error when there is no
/// device (as for the backend) or `src` does not validate.
pub fn eval_wgsl(
    src: &str,
    entry: &str,
    input: &[f32],
    n_out: usize,
    invocations: u32,
) -> Result<Vec<f32>> {
    let fail = |what: &str, e: String| ColonyError::Config(format!("eval_wgsl: {what}: {e}"));
    // naga first: its messages point into the source.
    crate::layout::validate(src).map_err(|e| fail("the shader does not compile", e))?;
    let ctx = crate::context::Ctx::get()?;
    let dev = &ctx.device;
    let scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
    let sm = dev.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("eval_wgsl"),
        source: wgpu::ShaderSource::Wgsl(src.into()),
    });
    let pipe = dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(entry),
        layout: None,
        module: &sm,
        entry_point: Some(entry),
        compilation_options: Default::default(),
        cache: None,
    });
    let inp = ctx.storage("eval_wgsl input", 4 * input.len() as u64);
    let out = ctx.storage("eval_wgsl output", 4 * n_out as u64);
    ctx.queue.write_buffer(&inp, 0, bytemuck::cast_slice(input));
    let bg = dev.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("eval_wgsl"),
        layout: &pipe.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: inp.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: out.as_entire_binding(),
            },
        ],
    });
    let mut enc = dev.create_command_encoder(&Default::default());
    enc.clear_buffer(&out, 0, None);
    {
        let mut pass = enc.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipe);
        pass.set_bind_group(0, &bg, &[]);
        pass.dispatch_workgroups(invocations.div_ceil(64), 1, 1);
    }
    ctx.queue.submit([enc.finish()]);
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(fail("the device refused the shader", e.to_string()));
    }
    let bytes = ctx.read(&[(&out, 4 * n_out as u64)])?;
    Ok(bytemuck::pod_collect_to_vec(&bytes[0]))
}
