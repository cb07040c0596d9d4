//! The library's one error type.

use std::path::PathBuf;

use ash::vk;

/// Everything that can go wrong in vkao. Every variant's message is one line that says what
/// was wrong and where, fit to be printed after `error: `.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The Vulkan loader library could not be loaded.
    #[error(
        "no Vulkan loader found ({0}); install libvulkan1 and a driver such as mesa-vulkan-drivers"
    )]
    NoVulkanLoader(String),

    /// vkCreateInstance failed in a way the loader uses for a driver it could not load: a
    /// driver manifest that is not JSON (`VK_ICD_FILENAMES`, `VK_DRIVER_FILES`) reads as
    /// out of host memory, a broken driver as an initialisation failure.
    #[error(
        "no Vulkan driver could be loaded (vkCreateInstance: {0}); check the driver \
         installation (mesa-vulkan-drivers) and VK_ICD_FILENAMES / VK_DRIVER_FILES if set"
    )]
    NoDriver(vk::Result),

    /// No physical device matched (none at all, or none whose name contains the filter).
    #[error("no Vulkan device found{}", filter_note(.0))]
    NoDevice(Option<String>),

    /// The chosen device lacks something vkao needs.
    #[error("Vulkan device `{device}` lacks required feature `{feature}`")]
    MissingFeature {
        /// The device's name.
        device: String,
        /// The missing feature or version, e.g. `Vulkan 1.3`.
        feature: &'static str,
    },

    /// The validation layer was asked for but is not installed.
    #[error("validation requested but VK_LAYER_KHRONOS_validation is not installed (install vulkan-validationlayers)")]
    NoValidationLayer,

    /// A Vulkan call failed.
    #[error("Vulkan call {call} failed: {result}")]
    Vulkan {
        /// The Vulkan function that failed, e.g. `vkCreateDevice`.
        call: &'static str,
        /// The error code it returned.
        result: vk::Result,
    },

    /// gpu-allocator could not provide memory.
    #[error("GPU memory allocation for {what} failed: {message}")]
    Allocation {
        /// The resource the memory was for.
        what: String,
        /// gpu-allocator's reason.
        message: String,
    },

    /// A pass touched a resource in a way the barrier tracker was not told about.
    #[error("barrier hazard on `{resource}`: {detail}")]
    Hazard {
        /// The resource's name.
        resource: String,
        /// What the access was and why it was not ready for it.
        detail: String,
    },

    /// A scene file could not be read or parsed.
    #[error("cannot load scene {path}: {message}")]
    SceneLoad {
        /// The scene file.
        path: PathBuf,
        /// Why it could not be read or parsed.
        message: String,
    },

    /// A scene was read but its geometry is unusable.
    #[error("invalid scene {scene}: {message}")]
    InvalidScene {
        /// The scene's name.
        scene: String,
        /// What is wrong with its geometry.
        message: String,
    },

    /// A setting outside its valid range. `setting` is the library's name for it (the field
    /// of [`crate::settings::AoSettings`] or [`crate::settings::FrameSettings`], such as
    /// `blur_radius`); front ends map it to their own option names. Any other message
    /// that names a setting gives that name in backticks (`` `near` ``), so that a front end
    /// can map it too; none names a command line's flag.
    #[error("invalid setting `{setting}`: must be {valid}, got {got}")]
    Setting {
        /// The setting's name in the library.
        setting: &'static str,
        /// Its valid range, in words (`between 1 and 64`).
        valid: String,
        /// The value given.
        got: String,
    },

    /// A camera, size or input that cannot produce an image.
    #[error("invalid {what}: {message}")]
    InvalidArgument {
        /// What was invalid, e.g. `camera` or `radius`.
        what: &'static str,
        /// Why, naming the option and the value given.
        message: String,
    },

    /// vkao broke one of its own invariants: a bug, never the caller's input.
    #[error("internal error (please report): {0}")]
    Invariant(String),

    /// Writing an output file failed.
    #[error("cannot write {path}: {message}")]
    Output {
        /// The file or folder being written.
        path: PathBuf,
        /// Why writing it failed.
        message: String,
    },
}

fn filter_note(filter: &Option<String>) -> String {
    match filter {
        Some(name) => format!(" whose name contains `{name}`"),
        None => " (is a Vulkan 1.3 driver such as mesa-vulkan-drivers installed?)".to_string(),
    }
}

impl Error {
    /// A failed Vulkan call, named for the message.
    pub(crate) fn vk(call: &'static str) -> impl FnOnce(vk::Result) -> Error {
        move |result| Error::Vulkan { call, result }
    }

    /// A setting outside `valid` (see [`Error::Setting`]).
    pub fn setting(setting: &'static str, valid: impl Into<String>, got: impl ToString) -> Error {
        let got = got.to_string();
        // A number whose plain digits run long (1e-300 as 0.000...1) is written short.
        let got = match got.parse::<f64>() {
            Ok(value) if got.len() > 24 => crate::figures::compact(value),
            _ => got,
        };
        Error::Setting {
            setting,
            valid: valid.into(),
            got,
        }
    }

    /// An input that cannot produce an image (see [`Error::InvalidArgument`]).
    pub fn invalid(what: &'static str, message: impl Into<String>) -> Error {
        Error::InvalidArgument {
            what,
            message: message.into(),
        }
    }
}

/// A number for a message: as Rust writes it in the usual range, in scientific notation
/// outside it (`1e300`, not three hundred digits).
pub(crate) fn number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-6..1e15).contains(&v.abs()) {
        v.to_string()
    } else {
        format!("{v:e}")
    }
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    #[test]
    fn numbers_stay_short() {
        assert_eq!(super::number(0.05), "0.05");
        assert_eq!(super::number(1e300), "1e300");
        assert_eq!(super::number(-1e-300), "-1e-300");
        assert_eq!(super::number(f64::NAN), "NaN");
    }
}
