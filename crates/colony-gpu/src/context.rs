//! The device, its pipelines, and the copies between host and device.

use colony_core::backend::Device;
use colony_core::{ColonyError, Result};
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// Entry points of colony.wgsl, in one pipeline each (all share one layout).
pub(crate) const KERNELS: &[&str] = &[
    "kick_drift",
    "kick",
    "polarity",
    "rescale",
    "forces_all",
    "forces_diss",
    "bin_cells",
    "bin_particles",
    "scatter_cells",
    "scatter_particles",
    "sort_cells",
    "sort_particles",
    "gather",
    "count_nlist",
    "fill_nlist",
    "fate",
    "apply_events",
    "decide",
    "copy_back",
    "clear_bins",
    "start_bins",
    "list_length",
    "probe",
];

/// Storage bindings of colony.wgsl (binding 0 is the uniform).
pub(crate) const N_STORAGE: u32 = 22;

pub(crate) struct Ctx {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
    pub layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    pub pipelines: Vec<wgpu::ComputePipeline>,
    /// The kernels compiled with added pair potentials, by their WGSL.
    variants: Mutex<HashMap<String, Arc<Vec<wgpu::ComputePipeline>>>>,
    pub scan_layout: wgpu::BindGroupLayout,
    pub scan_block: wgpu::ComputePipeline,
    pub scan_add: wgpu::ComputePipeline,
    /// The last read-back buffer, reused while large enough (most reads are the status).
    staging: Mutex<Option<wgpu::Buffer>>,
}

impl std::fmt::Debug for Ctx {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Ctx({} on {:?})", self.info.name, self.info.backend)
    }
}

fn layout_entries(n_storage: u32) -> Vec<wgpu::BindGroupLayoutEntry> {
    let mut e = vec![wgpu::BindGroupLayoutEntry {
        binding: 0,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }];
    for b in 1..=n_storage {
        e.push(wgpu::BindGroupLayoutEntry {
            binding: b,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: false },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        });
    }
    e
}

/// Where the pipeline of a kernel of colony.wgsl is in [`Ctx::pipelines`].
pub(crate) fn kernel_index(name: &str) -> usize {
    KERNELS
        .iter()
        .position(|k| *k == name)
        .expect("a kernel of colony.wgsl")
}

fn pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    entry: &str,
) -> wgpu::ComputePipeline {
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(entry),
        layout: Some(layout),
        module,
        entry_point: Some(entry),
        compilation_options: Default::default(),
        cache: None,
    })
}

fn no_device(why: String) -> ColonyError {
    ColonyError::Config(format!(
        "run.backend = \"gpu\": {why} (on a machine without a GPU, Mesa's CPU Vulkan driver lavapipe runs the GPU backend: Debian package mesa-vulkan-drivers)"
    ))
}

/// The adapter as the run summary records it.
pub(crate) fn adapter_of(info: &wgpu::AdapterInfo) -> Device {
    Device {
        name: info.name.clone(),
        api: format!("{:?}", info.backend),
        driver: info.driver.clone(),
        driver_info: info.driver_info.clone(),
        device_type: format!("{:?}", info.device_type),
        cpu_implementation: info.device_type == wgpu::DeviceType::Cpu,
    }
}

impl Ctx {
    pub(crate) fn adapter(&self) -> Device {
        adapter_of(&self.info)
    }

    fn new() -> Result<Ctx> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        desc.backends = wgpu::Backends::VULKAN;
        let instance = wgpu::Instance::new(desc);
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        }))
        .map_err(|e| no_device(format!("no Vulkan device found ({e})")))?;
        let info = adapter.get_info();
        log::info!("GPU backend on {}", adapter_of(&info).describe());
        let limits = adapter.limits();
        if limits.max_storage_buffers_per_shader_stage < N_STORAGE {
            return Err(no_device(format!(
                "{} binds {} storage buffers per shader, the kernels need {N_STORAGE}",
                info.name, limits.max_storage_buffers_per_shader_stage
            )));
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("colony"),
            required_features: wgpu::Features::empty(),
            required_limits: limits.clone(),
            ..Default::default()
        }))
        .map_err(|e| no_device(format!("{} refused a device: {e}", info.name)))?;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("colony.wgsl"),
            source: wgpu::ShaderSource::Wgsl(
                crate::layout::colony_shader(crate::layout::NO_ADDED_PAIR).into(),
            ),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("colony"),
            entries: &layout_entries(N_STORAGE),
        });
        let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("colony"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipelines = KERNELS
            .iter()
            .map(|k| pipeline(&device, &pl, &module, k))
            .collect();
        let scan_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scan.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shaders/scan.wgsl").into()),
        });
        let scan_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scan"),
            entries: &layout_entries(2),
        });
        let spl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scan"),
            bind_group_layouts: &[Some(&scan_layout)],
            immediate_size: 0,
        });
        let scan_block = pipeline(&device, &spl, &scan_module, "scan_block");
        let scan_add = pipeline(&device, &spl, &scan_module, "scan_add");
        Ok(Ctx {
            device,
            queue,
            info,
            limits,
            layout,
            pipeline_layout: pl,
            pipelines,
            variants: Mutex::new(HashMap::new()),
            scan_layout,
            scan_block,
            scan_add,
            staging: Mutex::new(None),
        })
    }

    /// The process's device, made on first use (shaders compile once per process).
    pub fn get() -> Result<Arc<Ctx>> {
        static CTX: OnceLock<Mutex<Option<Arc<Ctx>>>> = OnceLock::new();
        let cell = CTX.get_or_init(|| Mutex::new(None));
        let mut g = cell.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(c) = g.as_ref() {
            return Ok(c.clone());
        }
        let c = Arc::new(Ctx::new()?);
        *g = Some(c.clone());
        Ok(c)
    }

    pub fn kernel(&self, name: &str) -> &wgpu::ComputePipeline {
        &self.pipelines[kernel_index(name)]
    }

    /// Every kernel compiled with `added` as the definition of `added_pair_force`
    /// (see `layout::added_pair_source`), once per distinct source in a process.
    pub fn kernels_with(&self, added: &str) -> Result<Arc<Vec<wgpu::ComputePipeline>>> {
        let mut v = self.variants.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(k) = v.get(added) {
            return Ok(k.clone());
        }
        let src = crate::layout::colony_shader(added);
        crate::layout::validate(&src).map_err(|e| {
            ColonyError::Config(format!(
                "the WGSL twin of an added pair potential does not compile:\n{e}"
            ))
        })?;
        let module = self
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("colony.wgsl with added pair potentials"),
                source: wgpu::ShaderSource::Wgsl(src.into()),
            });
        let k: Arc<Vec<_>> = Arc::new(
            KERNELS
                .iter()
                .map(|e| pipeline(&self.device, &self.pipeline_layout, &module, e))
                .collect(),
        );
        v.insert(added.to_string(), k.clone());
        Ok(k)
    }

    fn buffer(&self, label: &str, bytes: u64, usage: wgpu::BufferUsages) -> wgpu::Buffer {
        self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: bytes.max(16).next_multiple_of(16),
            usage,
            mapped_at_creation: false,
        })
    }

    pub fn storage(&self, label: &str, bytes: u64) -> wgpu::Buffer {
        use wgpu::BufferUsages as U;
        self.buffer(label, bytes, U::STORAGE | U::COPY_SRC | U::COPY_DST)
    }

    /// A buffer of indirect dispatch arguments (filled by a copy: a dispatch may not
    /// bind its own argument buffer).
    pub fn indirect(&self, label: &str, bytes: u64) -> wgpu::Buffer {
        use wgpu::BufferUsages as U;
        self.buffer(label, bytes, U::INDIRECT | U::COPY_DST)
    }

    pub fn uniform(&self, label: &str, bytes: u64) -> wgpu::Buffer {
        use wgpu::BufferUsages as U;
        self.buffer(label, bytes, U::UNIFORM | U::COPY_DST)
    }

    /// Copies `bytes` from the start of each buffer to the host, in one submission.
    pub fn read(&self, parts: &[(&wgpu::Buffer, u64)]) -> Result<Vec<Vec<u8>>> {
        let total: u64 = parts.iter().map(|p| p.1.next_multiple_of(16)).sum();
        // One read at a time per device: the staging buffer is reused.
        let mut cached = self.staging.lock().unwrap_or_else(|e| e.into_inner());
        if cached.as_ref().is_none_or(|b| b.size() < total.max(16)) {
            *cached = Some(self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("readback"),
                size: total.max(16),
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }));
        }
        let staging = cached.as_ref().expect("a staging buffer").clone();
        let mut enc = self.device.create_command_encoder(&Default::default());
        let mut off = 0;
        for (b, n) in parts {
            let n4 = n.next_multiple_of(4);
            if n4 > 0 {
                enc.copy_buffer_to_buffer(b, 0, &staging, off, n4);
            }
            off += n.next_multiple_of(16);
        }
        let idx = self.queue.submit([enc.finish()]);
        let slice = staging.slice(..total.max(16));
        let done = Arc::new(Mutex::new(None));
        let d2 = done.clone();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            *d2.lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
        });
        let fail = |e: String| ColonyError::Config(format!("GPU: reading back failed: {e}"));
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: idx,
                timeout: None,
            })
            .map_err(|e| fail(e.to_string()))?;
        // Another thread's poll may be the one that runs our callback: wait for it.
        let t0 = std::time::Instant::now();
        loop {
            match done.lock().unwrap_or_else(|e| e.into_inner()).take() {
                Some(Ok(())) => break,
                Some(Err(e)) => return Err(fail(e.to_string())),
                None => {}
            }
            if t0.elapsed().as_secs() > 600 {
                return Err(fail("no answer from the device in 600 s".into()));
            }
            let _ = self.device.poll(wgpu::PollType::Poll);
            std::thread::yield_now();
        }
        let view = slice
            .get_mapped_range()
            .map_err(|e| ColonyError::Config(format!("GPU: mapping failed: {e}")))?;
        let mut out = Vec::with_capacity(parts.len());
        let mut off = 0usize;
        for (_, n) in parts {
            out.push(view[off..off + *n as usize].to_vec());
            off += n.next_multiple_of(16) as usize;
        }
        drop(view);
        staging.unmap();
        Ok(out)
    }
}

/// A command encoder that keeps one compute pass open across dispatches (a pass per
/// dispatch costs the driver and wgpu), closing it only for copies and clears.
pub(crate) struct Rec {
    enc: wgpu::CommandEncoder,
    pass: Option<wgpu::ComputePass<'static>>,
}

impl Rec {
    pub fn new(ctx: &Ctx) -> Rec {
        Rec {
            enc: ctx.device.create_command_encoder(&Default::default()),
            pass: None,
        }
    }

    pub fn pass(&mut self) -> &mut wgpu::ComputePass<'static> {
        if self.pass.is_none() {
            let p = self
                .enc
                .begin_compute_pass(&Default::default())
                .forget_lifetime();
            self.pass = Some(p);
        }
        self.pass.as_mut().expect("an open pass")
    }

    /// The encoder for a transfer command (ends the open pass).
    pub fn enc(&mut self) -> &mut wgpu::CommandEncoder {
        self.pass = None;
        &mut self.enc
    }

    pub fn finish(mut self) -> wgpu::CommandBuffer {
        self.pass = None;
        self.enc.finish()
    }
}
