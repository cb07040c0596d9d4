//! The headless renderer (feature `headless`): vkao's own depth prepass over a mesh, the AO
//! chain after it and the readback, submitted on vkao's own queue. The lab's command line
//! runs on it, and the product's tests use it as their oracle: an engine never needs it (it
//! hands [`crate::engine::EngineAo`] its own depth image).

mod builtin;
pub mod footprint;
mod frame;
mod mesh;
pub mod prepass;
mod scene;
mod shapes;

pub use frame::{read_floats, read_halves, record_readback, Frame, FrameResult};
pub use mesh::Mesh;
pub use scene::{framing_view, Scene, SceneView, BUILTIN_SCENES, DEFAULT_SCENE};
pub use shapes::square;
