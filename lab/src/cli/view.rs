//! What `render` and `bench` share: the view, the kernel options, the reference settings,
//! the device, and printing the validation log at the end of a run.

use std::sync::Arc;

use anyhow::{bail, Context as _, Result};
use vkao::headless::footprint::{gigabytes, DeviceMemory, Footprint};
use vkao::headless::Scene;
use vkao::settings::controls::Controls;
use vkao::settings::tile::DepthTile;
use vkao::settings::{AoSettings, FrameSettings};
use vkao::view::precision::MAX_RADIUS;
use vkao::view::{Camera, Projection};
use vkao::vk::{Context, ContextOptions, DeviceInfo, ValidationLog};
use vkao_lab::reference::{ReferenceSettings, MAX_SPP};
use vkao_lab::report::run::MemorySummary;
use vkao_lab::scene::{ExternalFiles, GeometryBudget, LoadOptions};

use super::args::{KernelArgs, ReferenceArgs, ViewArgs};

/// The view after the scene's defaults filled in what the flags left out, and the radius.
pub fn resolve_view(
    args: &ViewArgs,
    scene: &Scene,
    default_size: (u32, u32),
) -> Result<(FrameSettings, f64)> {
    let view = scene.default_view;
    let camera = Camera::new(
        args.eye.unwrap_or(view.camera.eye),
        args.target.unwrap_or(view.camera.target),
        args.up.unwrap_or(view.camera.up),
    );
    let projection = Projection {
        fov_y_degrees: args.fov_y.unwrap_or(view.projection.fov_y_degrees),
        near: args.near.unwrap_or(view.projection.near),
        far: args.far.unwrap_or(view.projection.far),
        reverse_z: args.reverse_z,
    };
    camera.validate()?;
    projection.validate()?;
    let settings = FrameSettings {
        width: args.width.unwrap_or(default_size.0),
        height: args.height.unwrap_or(default_size.1),
        camera,
        projection,
        off_centre: args.off_centre,
        guard_band: args.guard_band,
    };
    // A radius the scene's size chose is no flag the user gave: its error says so.
    if args.radius.is_none() && view.radius > MAX_RADIUS {
        bail!(
            "invalid scene {}: its size makes the default radius {:.3e}, beyond what 32-bit \
             floats can square in the kernels (at most {MAX_RADIUS:e}); scale the scene towards 1",
            scene.name,
            view.radius
        );
    }
    Ok((settings, args.radius.unwrap_or(view.radius)))
}

/// Checks a view before any work: `settings` against the device (the image size), then
/// against what 32-bit floats can hold ([`vkao::view::precision::check`]), then the memory a frame
/// with `ao` (and the reference, when `reference`) needs against what the device reports
/// ([`vkao::headless::footprint`]). Prints the estimate as a line on stdout, and each precision
/// warning on stderr; returns what it found.
pub fn check_view(
    ctx: &Context,
    settings: &FrameSettings,
    scene: &Scene,
    ao: &AoSettings,
    reference: bool,
) -> Result<ViewCheck> {
    settings.validate(ctx)?;
    // The library names settings; the CLI's messages name the flags that set them.
    let warnings: Vec<String> = match scene.mesh.bounds() {
        Some(bounds) => vkao::view::precision::check(settings, &bounds)?
            .iter()
            .map(|warning| super::flags::in_flags(warning))
            .collect(),
        None => Vec::new(),
    };
    let need = Footprint::of(settings, ao, &scene.mesh, reference);
    let memory = DeviceMemory::of(ctx);
    vkao::headless::footprint::check(settings, &need, &memory)?;
    check_host_memory(&need, reference)?;
    let rendered = settings.render_extent();
    say!(
        "frame: {}x{} ({}x{} rendered), about {} of device memory and {} on the host",
        settings.width,
        settings.height,
        rendered.width,
        rendered.height,
        gigabytes(need.device_total()),
        gigabytes(need.host_bytes)
    );
    for warning in &warnings {
        warn!("warning: {warning}");
    }
    Ok(ViewCheck {
        warnings,
        memory: MemorySummary {
            estimate: need,
            device: memory,
        },
    })
}

/// What [`check_view`] found.
pub struct ViewCheck {
    /// The precision warnings (already printed).
    pub warnings: Vec<String>,
    /// The memory estimate and what the device reports.
    pub memory: MemorySummary,
}

/// Every frame's view of a camera path through the precision and range checks a single
/// view gets ([`vkao::view::precision::check`]), before the first frame renders: an error
/// names the frame; a warning the first view did not give is printed once, at the first
/// frame that gives it (once per kind: later frames repeat it with other figures).
pub fn check_path_views(
    settings: &FrameSettings,
    cameras: &[vkao::view::Camera],
    scene: &Scene,
) -> Result<Vec<String>> {
    let Some(bounds) = scene.mesh.bounds() else {
        return Ok(Vec::new());
    };
    // A warning's kind: its words without its figures.
    let kind = |warning: &str| -> String {
        let figure = |w: &&str| w.starts_with(|c: char| c.is_ascii_digit() || c == '-');
        warning
            .split_whitespace()
            .filter(|w| !figure(w))
            .collect::<Vec<_>>()
            .join(" ")
    };
    // What the first view says is said already (check_view).
    let first = vkao::view::precision::check(settings, &bounds)?;
    let mut said = Vec::new();
    let mut warnings = Vec::new();
    for (i, camera) in cameras.iter().enumerate() {
        let view = FrameSettings {
            camera: *camera,
            ..*settings
        };
        let frame = || format!("frame {i} of {} of the path", cameras.len());
        let found = vkao::view::precision::check(&view, &bounds).with_context(frame)?;
        for warning in found {
            if !first.contains(&warning) && !said.contains(&kind(&warning)) {
                let text = format!("{}: {}", frame(), super::flags::in_flags(&warning));
                warn!("warning: {text}");
                warnings.push(text);
                said.push(kind(&warning));
            }
        }
    }
    Ok(warnings)
}

/// Checks, before any work, that `out` can be the output folder: a folder in which no
/// folder has the `manifest`'s or an `owned` name (the run writes files there), or a name
/// (not a dangling symbolic link) whose nearest existing ancestor is a folder. Either way
/// an entry is made there and removed at once ([`vkao_lab::output::probe_folder`]), since
/// permission bits do not tell (root on /proc). Nothing else is created
/// ([`create_out_folder`] does that once there is something to write).
pub fn check_out_folder(out: &std::path::Path, manifest: &str, owned: &[String]) -> Result<()> {
    let refuse =
        |why: String| anyhow::anyhow!("cannot create output folder {}: {why}", out.display());
    if let Ok(metadata) = std::fs::metadata(out) {
        if !metadata.is_dir() {
            return Err(refuse(
                "a file of that name exists and is not a folder".into(),
            ));
        }
        // A folder where the run would write one of its files stops the set's final move:
        // found now, not after the work.
        let names = owned.iter().map(String::as_str).chain([manifest]);
        if let Some(name) = names.into_iter().find(|n| out.join(n).is_dir()) {
            bail!(
                "cannot write into {}: {} is a folder, where vkao writes a file of that name",
                out.display(),
                out.join(name).display()
            );
        }
        return vkao_lab::output::probe_folder(out)
            .map_err(|e| anyhow::anyhow!("cannot write into {}: {e}", out.display()));
    }
    if let Ok(link) = std::fs::read_link(out) {
        return Err(refuse(format!(
            "it is a symbolic link to {}, which does not exist",
            link.display()
        )));
    }
    let absolute = std::path::absolute(out).map_err(|e| refuse(e.to_string()))?;
    let ancestor = absolute
        .ancestors()
        .skip(1)
        .find(|a| std::fs::symlink_metadata(a).is_ok())
        .ok_or_else(|| refuse("no part of the path exists".into()))?;
    if !std::fs::metadata(ancestor).is_ok_and(|m| m.is_dir()) {
        return Err(refuse(format!("{} is not a folder", ancestor.display())));
    }
    vkao_lab::output::probe_folder(ancestor)
        .map_err(|e| refuse(format!("{} is not writable ({e})", ancestor.display())))
}

/// Creates the output folder (and its parents) if missing; a file of its name is named as
/// such (the system would say only "File exists").
pub fn create_out_folder(out: &std::path::Path) -> Result<()> {
    if let Ok(metadata) = std::fs::metadata(out) {
        if !metadata.is_dir() {
            bail!(
                "cannot create output folder {}: a file of that name exists and is not a folder",
                out.display()
            );
        }
    }
    std::fs::create_dir_all(out)
        .with_context(|| format!("cannot create output folder {}", out.display()))
}

/// The line announcing the reference's ray tracing (its bar is drawn only on a terminal).
pub fn reference_stage(settings: &FrameSettings, reference: &ReferenceSettings) -> String {
    let pixels = u64::from(settings.width) * u64::from(settings.height);
    format!(
        "reference: {}x{} at {} spp, up to {:.3} Mrays (unless cached)",
        settings.width,
        settings.height,
        reference.spp,
        (pixels * (1 + u64::from(reference.spp))) as f64 * 1e-6
    )
}

/// Refuses a run whose host memory (the scene, readbacks, and with the reference its
/// ray-tracing structure) exceeds what this process may still take, before the reference
/// builds that structure: one line instead of an abort.
fn check_host_memory(need: &Footprint, reference: bool) -> Result<()> {
    host_memory_fits(need, reference, vkao_lab::scene::host_available_bytes())
}

/// [`check_host_memory`] against `available` bytes (`None`: unknown, nothing refused).
fn host_memory_fits(need: &Footprint, reference: bool, available: Option<u64>) -> Result<()> {
    let Some(available) = available else {
        return Ok(());
    };
    if need.host_bytes > available {
        bail!(
            "invalid scene size: the run needs about {} of host memory{}, more than the {} \
             this process may still take; use a smaller scene{}",
            gigabytes(need.host_bytes),
            if reference {
                ", the reference's ray-tracing structure included"
            } else {
                ""
            },
            gigabytes(available),
            if reference {
                " or leave the reference out"
            } else {
                ""
            }
        );
    }
    Ok(())
}

/// Prints the machine a run measured on: the Vulkan device and, since a software Vulkan's
/// device string is the same on very different processors, the CPU.
pub fn say_machine(info: &vkao::vk::DeviceInfo) {
    say!("device: {} ({})", info.name, info.driver);
    say!("cpu: {}", vkao_lab::cpu::Cpu::this_machine().describe());
}

/// The scene the flags name, its external files allowed and its geometry bounded as they
/// say.
pub fn load_scene(view: &ViewArgs) -> Result<Scene> {
    let files = if view.scene_files_anywhere {
        ExternalFiles::Anywhere
    } else {
        ExternalFiles::SceneFolder
    };
    let geometry = match view.max_scene_gib {
        Some(gib) if gib.is_finite() && gib > 0.0 && gib < 1e9 => {
            let budget = GeometryBudget::given_gib(gib);
            budget.check_mappable().map_err(anyhow::Error::msg)?;
            budget
        }
        Some(gib) => bail!("--max-scene-gib must be a positive number of GiB below 1e9, got {gib}"),
        None => GeometryBudget::for_this_host(),
    };
    let options = LoadOptions { files, geometry };
    Ok(vkao_lab::scene::load_with(&view.scene, &options)?)
}

/// The scene, its view (`default_size` unless the flags give one) and the default AO
/// settings at the view's radius with the kernel options applied: what `vkao bench` and
/// `vkao timing` start from.
pub fn scene_and_base(
    view: &ViewArgs,
    kernel: &KernelArgs,
    default_size: (u32, u32),
) -> Result<(Scene, FrameSettings, AoSettings)> {
    // Every setting the flags give is checked before the scene is read (with R 1 until
    // the scene gives the default).
    let mut base = with_kernel_args(
        AoSettings {
            radius: view.radius.unwrap_or(1.0),
            ..AoSettings::default()
        },
        kernel,
    )?;
    base.validate()?;
    let scene = load_scene(view)?;
    let (settings, radius) = resolve_view(view, &scene, default_size)?;
    base.radius = radius;
    Ok((scene, settings, base))
}

/// `ao` with the kernel options applied, checked.
pub fn with_kernel_args(mut ao: AoSettings, args: &KernelArgs) -> Result<AoSettings> {
    let tile = DepthTile {
        group: args.workgroup,
        apron: args.apron,
        ..DepthTile::default()
    };
    ao.bias_degrees = args.bias;
    ao.thickness = args.thickness.0;
    ao.max_radius_px = args.max_radius_px;
    ao.blur_radius = args.blur_radius;
    ao.denoise = args.denoise;
    ao.normals = args.normals;
    ao.temporal_frames = args.temporal;
    ao.resolution = args.resolution;
    ao.controls = Controls {
        power: args.power,
        intensity: args.intensity,
        fade: args.fade,
        blur_sharpness: args.blur_sharpness,
    };
    ao.bent_normals = args.bent_normals;
    ao.tile = if args.direct_fetch {
        tile.direct()
    } else if args.shared_tile {
        tile.shared()
    } else {
        tile
    };
    ao.validate()?;
    Ok(ao)
}

/// `ao` with its depth reads resolved for the device ([`DepthTile::for_device`]) unless a
/// flag chose them, as the library's plan resolves them: reports name the reads that ran.
pub fn for_device(mut ao: AoSettings, device: &DeviceInfo) -> AoSettings {
    ao.tile = ao.tile.for_device(device.is_cpu());
    ao
}

/// The reference settings of the flags, checked.
pub fn reference_settings(args: &ReferenceArgs) -> Result<ReferenceSettings> {
    if !(1..=MAX_SPP).contains(&args.spp) {
        bail!(
            "invalid spp: --spp must be between 1 and {MAX_SPP}, got {}",
            args.spp
        );
    }
    Ok(ReferenceSettings {
        spp: args.spp,
        seed: args.seed,
        cache_dir: if args.no_cache {
            None
        } else {
            ReferenceSettings::default().cache_dir
        },
        progress: true,
    })
}

/// Checks a frame count.
pub fn check_frames(frames: u32) -> Result<()> {
    if !(1..=1000).contains(&frames) {
        bail!("invalid frames: --frames must be between 1 and 1000, got {frames}");
    }
    Ok(())
}

/// Checks the frame and warm-up counts of a measuring command.
pub fn check_runs(frames: u32, warmup: u32) -> Result<()> {
    check_frames(frames)?;
    if warmup > 1000 {
        bail!("invalid warmup: --warmup must be at most 1000, got {warmup}");
    }
    Ok(())
}

/// The device of `--device`/`VKAO_DEVICE`, validated with `--validate`/`VKAO_VALIDATE=1`.
pub fn create_context(validate: bool, device: Option<&str>) -> Result<Arc<Context>> {
    let mut options = ContextOptions::from_env();
    options.validate |= validate;
    // Messages are printed after a successful run: a failed one prints only its error line.
    options.echo_validation = false;
    if let Some(device) = device {
        options.device_filter = Some(device.to_string());
    }
    Ok(Context::new(&options)?)
}

/// Prints what the validation layer delivered (call after the device is gone, so that its
/// destruction is validated too).
pub fn print_validation(log: Option<Arc<ValidationLog>>) {
    if let Some(log) = log {
        for message in log.messages() {
            warn!("{message}");
        }
        warn!(
            "validation: {} warnings, {} errors",
            log.warnings(),
            log.errors()
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_beyond_the_hosts_memory_is_refused_naming_the_reference() {
        let need = Footprint {
            device_bytes: 1,
            geometry_bytes: 0,
            readback_bytes: 1,
            host_bytes: 5_000_000_000,
        };
        let text = host_memory_fits(&need, true, Some(3_000_000_000))
            .unwrap_err()
            .to_string();
        assert_eq!(
            text,
            "invalid scene size: the run needs about 5.0 GB of host memory, the reference's \
             ray-tracing structure included, more than the 3.0 GB this process may still \
             take; use a smaller scene or leave the reference out"
        );
        assert!(host_memory_fits(&need, true, Some(6_000_000_000)).is_ok());
        assert!(host_memory_fits(&need, false, None).is_ok());
    }
}
