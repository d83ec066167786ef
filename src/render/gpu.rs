//! Adapter and device: a hardware adapter where there is one, else the
//! software one (Mesa's lavapipe through Vulkan, or llvmpipe through
//! GL/EGL). `WGPU_BACKEND` and `WGPU_ADAPTER_NAME` are honoured.

use wgpu::{Adapter, Device, DeviceType, Instance, Queue};

#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error(
        "no graphics adapter found (install Mesa's software adapter: apt-get install mesa-vulkan-drivers)"
    )]
    NoAdapter,
    #[error("the adapter {0} refused a device: {1}")]
    Device(String, String),
    #[error("rendering failed: {0}")]
    Render(String),
}

/// One line describing an adapter: name, backend and kind.
pub fn describe(adapter: &Adapter) -> String {
    let i = adapter.get_info();
    let kind = match i.device_type {
        DeviceType::Cpu => "software",
        DeviceType::DiscreteGpu => "discrete GPU",
        DeviceType::IntegratedGpu => "integrated GPU",
        DeviceType::VirtualGpu => "virtual GPU",
        DeviceType::Other => "other",
    };
    format!("{} ({:?}, {kind})", i.name, i.backend)
}

/// A headless instance (no display handle), configured from the environment.
pub fn headless_instance() -> Instance {
    Instance::new(wgpu::InstanceDescriptor::new_without_display_handle().with_env())
}

/// Ranks adapters: hardware first, then Vulkan over GL; the software adapter
/// is the fallback. `prefer_software` reverses the first rule (tests: the
/// same pixels on every machine).
pub fn pick_adapter(instance: &Instance, prefer_software: bool) -> Result<Adapter, GpuError> {
    let mut adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
    if let Ok(name) = std::env::var("WGPU_ADAPTER_NAME") {
        let name = name.to_lowercase();
        adapters.retain(|a| a.get_info().name.to_lowercase().contains(&name));
    }
    adapters.retain(|a| a.get_info().backend != wgpu::Backend::Noop);
    adapters.sort_by_key(|a| {
        let info = a.get_info();
        let soft = info.device_type == DeviceType::Cpu;
        let hw_rank = if soft == prefer_software { 0 } else { 1 };
        let backend = match info.backend {
            wgpu::Backend::Vulkan => 0,
            wgpu::Backend::Metal | wgpu::Backend::Dx12 => 1,
            wgpu::Backend::Gl => 2,
            _ => 3,
        };
        (hw_rank, backend)
    });
    adapters.into_iter().next().ok_or(GpuError::NoAdapter)
}

/// A device with the adapter's default limits (downlevel-safe).
pub fn request_device(adapter: &Adapter) -> Result<(Device, Queue), GpuError> {
    let desc = wgpu::DeviceDescriptor {
        label: Some("tetherquad"),
        required_features: wgpu::Features::empty(),
        required_limits: adapter.limits(),
        experimental_features: wgpu::ExperimentalFeatures::disabled(),
        memory_hints: wgpu::MemoryHints::Performance,
        trace: wgpu::Trace::Off,
    };
    pollster::block_on(adapter.request_device(&desc))
        .map_err(|e| GpuError::Device(describe(adapter), e.to_string()))
}

/// Multisampling choice.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Msaa {
    /// 4× on hardware adapters, off on software ones: there 4× costs about
    /// 2.7× the frame (1280×720 on lavapipe: 28 ms against 10.6 ms).
    #[default]
    Auto,
    Off,
    /// 4× wherever the adapter supports it for the format.
    On,
}

impl std::str::FromStr for Msaa {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(Msaa::Auto),
            "off" | "1" => Ok(Msaa::Off),
            "on" | "4" => Ok(Msaa::On),
            other => Err(format!(
                "MSAA must be auto, on (4) or off (1), got {other:?}"
            )),
        }
    }
}

/// The sample count for `format` on `adapter` under the choice `m`.
pub fn msaa_samples(adapter: &Adapter, format: wgpu::TextureFormat, m: Msaa) -> u32 {
    let supported = adapter
        .get_texture_format_features(format)
        .flags
        .sample_count_supported(4);
    let software = adapter.get_info().device_type == DeviceType::Cpu;
    match m {
        Msaa::Off => 1,
        Msaa::On if supported => 4,
        Msaa::Auto if supported && !software => 4,
        _ => 1,
    }
}
