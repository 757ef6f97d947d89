//! Finding a GPU and opening a device, headless. Which adapter is used can be pinned with
//! `ODORI_ADAPTER=<part of its name>` (e.g. `llvmpipe` for lavapipe).

use super::RenderError;

/// The wgpu instance, adapter, device and queue, shared by renderers and targets.
pub struct GpuContext {
    pub instance: wgpu::Instance,
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
}

impl GpuContext {
    /// Opens the first suitable adapter without any window. Fails (never falls back to
    /// nothing) when there is none, with a message saying what to install.
    pub fn headless() -> Result<GpuContext, RenderError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        if std::env::var_os("WGPU_BACKEND").is_none() {
            desc.backends = wgpu::Backends::VULKAN;
        }
        let backends = format!("{:?}", desc.backends);
        let instance = wgpu::Instance::new(desc);
        let adapter = pick_adapter(&instance, &backends)?;
        Self::with_adapter(instance, adapter)
    }

    /// Opens a device on a chosen adapter.
    pub fn with_adapter(
        instance: wgpu::Instance,
        adapter: wgpu::Adapter,
    ) -> Result<GpuContext, RenderError> {
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("odori"),
            required_features: wgpu::Features::empty(),
            required_limits: adapter.limits(),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| RenderError::Device {
            adapter: info.name.clone(),
            why: e.to_string(),
        })?;
        // wgpu's default handler panics; odori reports errors through error scopes instead
        // (see `Offscreen::render`) and only logs what escapes them.
        device.on_uncaptured_error(std::sync::Arc::new(|e: wgpu::Error| {
            eprintln!("odori: GPU error: {e}");
        }));
        Ok(GpuContext {
            instance,
            adapter,
            device,
            queue,
        })
    }

    /// "name (backend, device type)" of the adapter in use.
    pub fn adapter_name(&self) -> String {
        let i = self.adapter.get_info();
        format!("{} ({:?}, {:?})", i.name, i.backend, i.device_type)
    }

    /// Waits for all submitted GPU work, with a timeout.
    pub fn wait(&self) -> Result<(), RenderError> {
        let seconds = 60;
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: Some(std::time::Duration::from_secs(seconds)),
            })
            .map(|_| ())
            .map_err(|e| match e {
                wgpu::PollError::Timeout => RenderError::Timeout { seconds },
                other => RenderError::Readback(other.to_string()),
            })
    }
}

fn pick_adapter(instance: &wgpu::Instance, backends: &str) -> Result<wgpu::Adapter, RenderError> {
    let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
    if adapters.is_empty() {
        return Err(RenderError::NoAdapter {
            backends: backends.to_string(),
        });
    }
    if let Ok(wanted) = std::env::var("ODORI_ADAPTER") {
        let lower = wanted.to_lowercase();
        let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
        return adapters
            .into_iter()
            .find(|a| a.get_info().name.to_lowercase().contains(&lower))
            .ok_or(RenderError::AdapterNotFound {
                wanted,
                available: names.join(", "),
            });
    }
    // Prefer a real GPU, then anything else (lavapipe reports itself as a CPU device).
    let rank = |a: &wgpu::Adapter| match a.get_info().device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 3,
        wgpu::DeviceType::Other => 4,
    };
    let mut adapters = adapters;
    adapters.sort_by_key(rank);
    Ok(adapters.remove(0))
}
