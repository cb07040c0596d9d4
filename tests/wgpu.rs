//! vkao inside a headless wgpu 30 application on lavapipe, with validation and
//! synchronization validation on: `examples/wgpu_headless.rs` renders depth with wgpu,
//! records gtao with vkao from wgpu's textures on wgpu's queue, and copies the AO out with
//! wgpu. Its AO must be vkao's own frame of the same depth, bit for bit, with no validation
//! message: for one frame, and for frames accumulated over wgpu's submissions, with up to
//! three in flight. It asks for its memory before creating its object and prepares its
//! settings, as an engine does at load time.

#[path = "../examples/wgpu_headless.rs"]
mod example;

use std::sync::{Arc, Mutex};

use ash::vk;

use vkao::settings::AoSettings;

use vkao::headless::Frame;
use vkao::headless::Scene;
use vkao::vk::{Context, ContextOptions, DeviceMemoryHook, HookedMemory, HostOptions, MemoryHook};
use vkao::Method;

/// Runs the example for `frames` frames, up to `in_flight` at once, and compares its AO
/// with as many frames of vkao's own, from the same depth.
fn compare_with_vkaos_own_frames(frames: u32, in_flight: u32) -> Compared {
    compare_with_options(frames, in_flight, |_| HostOptions::default())
}

/// [`compare_with_vkaos_own_frames`] with the context's options made by `options`.
fn compare_with_options(
    frames: u32,
    in_flight: u32,
    options: impl FnOnce(&wgpu::Device) -> HostOptions,
) -> Compared {
    let run = example::run(64, 40, frames, in_flight, options).expect("the example runs");
    assert!(run.validation.is_empty(), "{:#?}", run.validation);
    let mapping = run.settings.projection.depth_mapping();
    assert!(
        run.depth.iter().any(|&d| d != mapping.background),
        "wgpu rendered geometry"
    );
    // vkao's own frame, from the depth wgpu rendered.
    let ctx = Context::new(&ContextOptions {
        device_filter: std::env::var("VKAO_DEVICE").ok(),
        validate: true,
        echo_validation: true,
    })
    .unwrap();
    let scene = Scene::builtin("boxes").unwrap();
    let settings = AoSettings {
        methods: vec![Method::Gtao],
        radius: run.radius,
        temporal_frames: if frames > 1 { frames } else { 0 },
        ..AoSettings::default()
    };
    let mut frame = Frame::new(&ctx, &scene.mesh, run.settings, settings).unwrap();
    let mut own = Vec::new();
    let mut first = Vec::new();
    for index in 0..frames {
        frame.set_frame_index(index);
        own = frame.render_from_depth(&run.depth).unwrap().ao.remove(0).1;
        if index == 0 {
            first = own.clone();
        }
    }
    // Accumulated frames are not the first frame again.
    assert_eq!(frames > 1, own != first, "{frames} frames");
    assert_eq!(
        run.ao, own,
        "wgpu's AO is vkao's own frame of the same depth ({frames} frames)"
    );
    assert!(run.ao.iter().any(|&k| k < 0.9), "the boxes occlude");
    let log = ctx.validation().unwrap();
    assert_eq!((log.warnings(), log.errors()), (0, 0));
    // The example prepares its settings: its frames create no pipeline.
    let (prepared, after_frames) = run.pipelines;
    assert!(prepared > 0);
    assert_eq!(after_frames, prepared, "no pipeline created in a frame");
    Compared {
        passes: run.passes.into_iter().map(|(p, _)| p).collect(),
        memory: run.memory,
        memory_images: run.memory_images,
    }
}

/// What a run compared with vkao's own frames reported.
struct Compared {
    /// The names of the passes vkao timed.
    passes: Vec<String>,
    /// The bytes the example's memory query gave, and vkao's allocations held.
    memory: (u64, u64),
    /// How many images the query listed.
    memory_images: usize,
}

/// The passes vkao timed over `frames` frames, `in_flight` at once, with vkao's own
/// allocator: what it holds is what the example asked for before creating its object
/// (within the driver's 4 KiB alignment an image).
fn passes_of_vkaos_own_frames(frames: u32, in_flight: u32) -> Vec<String> {
    let compared = compare_with_vkaos_own_frames(frames, in_flight);
    let (needed, allocated) = compared.memory;
    let slack = 4096 * compared.memory_images as u64;
    assert!(
        needed > 0 && allocated >= needed && allocated <= needed + slack,
        "{needed} bytes asked, {allocated} allocated"
    );
    compared.passes
}

#[test]
fn the_wgpu_example_gives_vkaos_own_frame_of_wgpus_depth_with_no_validation_message() {
    assert_eq!(
        passes_of_vkaos_own_frames(1, 1),
        ["linear_depth", "gtao", "gtao.denoise", "output"]
    );
}

#[test]
fn accumulation_over_wgpus_submissions_gives_vkaos_own_accumulated_frames() {
    // Four frames, each a submission of its own on wgpu's queue: the history carries over,
    // with one frame in flight and with two (each waiting only for the one two back).
    assert_eq!(
        passes_of_vkaos_own_frames(4, 2),
        passes_of_vkaos_own_frames(4, 1)
    );
    assert_eq!(
        passes_of_vkaos_own_frames(4, 3),
        [
            "linear_depth",
            "gtao",
            // The one-pass denoise accumulates in the same dispatch.
            "gtao.temporal_denoise",
            "output"
        ]
    );
}

/// An application's allocator as the hook sees it: one allocation of wgpu's device a
/// resource, counted.
struct CountingHook {
    device: ash::Device,
    memory: vk::PhysicalDeviceMemoryProperties,
    /// Allocations made and freed.
    counts: Mutex<(u32, u32)>,
}

impl DeviceMemoryHook for CountingHook {
    fn allocate(
        &self,
        _name: &str,
        requirements: vk::MemoryRequirements,
    ) -> Result<HookedMemory, String> {
        let device_local = |i: &u32| {
            let flags = self.memory.memory_types[*i as usize].property_flags;
            requirements.memory_type_bits & (1 << i) != 0
                && flags.contains(vk::MemoryPropertyFlags::DEVICE_LOCAL)
        };
        let index = (0..self.memory.memory_type_count)
            .find(device_local)
            .ok_or("no device-local memory type")?;
        let info = vk::MemoryAllocateInfo::default()
            .allocation_size(requirements.size)
            .memory_type_index(index);
        // SAFETY: a valid allocate info on wgpu's live device; freed in `free`.
        let memory =
            unsafe { self.device.allocate_memory(&info, None) }.map_err(|e| e.to_string())?;
        self.counts.lock().unwrap().0 += 1;
        Ok(HookedMemory {
            memory,
            offset: 0,
            size: requirements.size,
            memory_type_index: index,
        })
    }

    fn free(&self, memory: HookedMemory) {
        // SAFETY: allocated above; vkao gives it back once the GPU no longer uses it.
        unsafe { self.device.free_memory(memory.memory, None) };
        self.counts.lock().unwrap().1 += 1;
    }
}

#[test]
fn the_applications_memory_hook_backs_vkao_on_wgpus_device() {
    let hook: Mutex<Option<Arc<CountingHook>>> = Mutex::new(None);
    let compared = compare_with_options(1, 1, |device| {
        // SAFETY: the example's device is on the Vulkan backend and outlives the hook's use.
        let (instance, physical, raw) = unsafe { vkao::wgpu_interop::raw_device(device) }.unwrap();
        // SAFETY: wgpu's live instance and physical device.
        let memory = unsafe { instance.get_physical_device_memory_properties(physical) };
        let counting = Arc::new(CountingHook {
            device: raw,
            memory,
            counts: Mutex::new((0, 0)),
        });
        *hook.lock().unwrap() = Some(counting.clone());
        HostOptions {
            memory_hook: Some(MemoryHook(counting)),
            ..HostOptions::default()
        }
    });
    assert_eq!(
        compared.passes,
        ["linear_depth", "gtao", "gtao.denoise", "output"]
    );
    // vkao's own allocator holds nothing: the application's memory backs every byte.
    let (needed, allocated) = compared.memory;
    assert!(needed > 0);
    assert_eq!(allocated, 0);
    let counts = *hook
        .lock()
        .unwrap()
        .as_ref()
        .unwrap()
        .counts
        .lock()
        .unwrap();
    // Every intermediate came from the application, and went back.
    assert!(counts.0 >= 3, "{counts:?}");
    assert_eq!(counts.0, counts.1, "{counts:?}");
}
