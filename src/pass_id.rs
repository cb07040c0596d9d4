//! The passes a frame records, by identity: the timer's scope names and every report's pass
//! names come from here, so nothing matches pass names by prefix.

use std::fmt;

use crate::settings::method::Method;
use crate::vk::timer;

/// GPU time of one pass of the chain.
pub type PassTime = timer::PassTime<PassId>;
/// GPU time of one pass of the chain over several frames.
pub type PassStats = timer::PassStats<PassId>;
/// The timestamp scopes of the chain's passes.
pub type PassTimer = timer::Timer<PassId>;
/// What recording the chain's passes needs at hand.
pub type PassRecorder<'a> = crate::vk::Recorder<'a, PassId>;

/// One timed pass.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum PassId {
    /// The headless renderer's depth prepass.
    Prepass,
    /// The headless renderer's upload of a given depth buffer (instead of the prepass).
    DepthUpload,
    /// Stored depth to linear view depth.
    LinearDepth,
    /// Linear depth at half resolution, for half-resolution AO.
    Downsample,
    /// A method's AO kernel.
    Kernel(Method),
    /// A method's temporal accumulation, as a pass of its own.
    Temporal(Method),
    /// A method's one-pass denoise that also accumulates (instead of the accumulation's
    /// pass and the denoise).
    TemporalDenoise(Method),
    /// The horizontal pass of a method's blur.
    BlurHorizontal(Method),
    /// The vertical pass of a method's blur.
    BlurVertical(Method),
    /// A method's one-pass denoise (instead of the blur's two passes).
    Denoise(Method),
    /// The horizontal pass of the blur of a method's bent normals.
    BentBlurHorizontal(Method),
    /// The vertical pass of the blur of a method's bent normals.
    BentBlurVertical(Method),
    /// A method's half-resolution result upsampled to full resolution.
    Upsample(Method),
    /// The artistic controls applied to a method's result.
    Controls(Method),
    /// The engine API's copy of the result into the host's output image.
    Output,
    /// The engine API's copy of the bent normals into the host's image.
    BentNormalOutput,
}

impl PassId {
    /// The method whose own work this pass is (its kernel, accumulation, blur, upsample or
    /// controls), if any.
    pub fn method(self) -> Option<Method> {
        match self {
            PassId::Kernel(m)
            | PassId::Temporal(m)
            | PassId::TemporalDenoise(m)
            | PassId::BlurHorizontal(m)
            | PassId::BlurVertical(m)
            | PassId::Denoise(m)
            | PassId::BentBlurHorizontal(m)
            | PassId::BentBlurVertical(m)
            | PassId::Upsample(m)
            | PassId::Controls(m) => Some(m),
            _ => None,
        }
    }

    /// Whether this denoises AO (not bent normals): one of the blur's two passes, or the
    /// one-pass denoise (accumulating or not).
    pub fn is_blur(self) -> bool {
        matches!(
            self,
            PassId::BlurHorizontal(_)
                | PassId::BlurVertical(_)
                | PassId::Denoise(_)
                | PassId::TemporalDenoise(_)
        )
    }

    /// Whether this accumulates: the accumulation's pass, or the accumulating denoise.
    pub fn accumulates(self) -> bool {
        matches!(self, PassId::Temporal(_) | PassId::TemporalDenoise(_))
    }
}

impl fmt::Display for PassId {
    /// The name reports use: `prepass`, `depth_upload`, `linear_depth`, `downsample`,
    /// `METHOD`, `METHOD.temporal`, `METHOD.temporal_denoise`, `METHOD.blur_h`,
    /// `METHOD.blur_v`, `METHOD.denoise`, `METHOD.bent_blur_h`, `METHOD.bent_blur_v`,
    /// `METHOD.upsample`, `METHOD.controls`, `output`, `bent_normal_output`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PassId::Prepass => f.write_str("prepass"),
            PassId::DepthUpload => f.write_str("depth_upload"),
            PassId::LinearDepth => f.write_str("linear_depth"),
            PassId::Downsample => f.write_str("downsample"),
            PassId::Kernel(m) => f.write_str(m.name()),
            PassId::Temporal(m) => write!(f, "{}.temporal", m.name()),
            PassId::TemporalDenoise(m) => write!(f, "{}.temporal_denoise", m.name()),
            PassId::BlurHorizontal(m) => write!(f, "{}.blur_h", m.name()),
            PassId::BlurVertical(m) => write!(f, "{}.blur_v", m.name()),
            PassId::Denoise(m) => write!(f, "{}.denoise", m.name()),
            PassId::BentBlurHorizontal(m) => write!(f, "{}.bent_blur_h", m.name()),
            PassId::BentBlurVertical(m) => write!(f, "{}.bent_blur_v", m.name()),
            PassId::Upsample(m) => write!(f, "{}.upsample", m.name()),
            PassId::Controls(m) => write!(f, "{}.controls", m.name()),
            PassId::Output => f.write_str("output"),
            PassId::BentNormalOutput => f.write_str("bent_normal_output"),
        }
    }
}

impl serde::Serialize for PassId {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_methods() {
        assert_eq!(
            PassId::BlurVertical(Method::Gtao).to_string(),
            "gtao.blur_v"
        );
        assert_eq!(PassId::Kernel(Method::Hbao).to_string(), "hbao");
        assert_eq!(PassId::Temporal(Method::Gtao).to_string(), "gtao.temporal");
        assert_eq!(PassId::Controls(Method::Hemi).to_string(), "hemi.controls");
        assert_eq!(PassId::Controls(Method::Hemi).method(), Some(Method::Hemi));
        assert_eq!(PassId::Upsample(Method::Gtao).to_string(), "gtao.upsample");
        assert_eq!(PassId::Downsample.method(), None);
        assert_eq!(PassId::LinearDepth.method(), None);
        assert_eq!(
            PassId::BlurHorizontal(Method::Ssao).method(),
            Some(Method::Ssao)
        );
        assert!(PassId::BlurHorizontal(Method::Ssao).is_blur());
        assert!(!PassId::Kernel(Method::Ssao).is_blur());
        assert!(PassId::Denoise(Method::Gtao).is_blur());
        assert_eq!(PassId::Denoise(Method::Gtao).to_string(), "gtao.denoise");
        let fused = PassId::TemporalDenoise(Method::Gtao);
        assert_eq!(fused.to_string(), "gtao.temporal_denoise");
        assert!(fused.is_blur() && fused.accumulates());
        assert!(PassId::Temporal(Method::Gtao).accumulates());
        assert!(!PassId::Denoise(Method::Gtao).accumulates());
    }
}
