//! How a view sees the scene: the image size, the camera, the projection and the depth values it stores, how
//! far a depth read back from a buffer may be from the true one, and what 32-bit floats can
//! hold of a view. Vocabulary that the engine API and the headless renderer share.

mod bounds;
mod camera;
pub mod depth_error;
mod frame_settings;
mod motion;
pub mod precision;
mod projection;

pub use bounds::Bounds;
pub use camera::Camera;
pub use frame_settings::FrameSettings;
pub use motion::CameraMotion;
pub use projection::{
    check_jitter, ClipDepth, DepthMapping, Far, Frustum, Projection, MAX_JITTER_PIXELS,
};
