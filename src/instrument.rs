//! The seam the lab's timing tools measure through: what runs in a method's kernel slot.
//! The library always runs each method's own kernel ([`KernelCode::for_method`]); `vkao
//! timing` swaps in measurement kernels of the same bindings, push constants and dispatch, so
//! their times compare side by side in one frame. The module is always compiled, so that no
//! feature of the lab changes what an engine links (its frame constructor comes with the
//! headless renderer it builds on); hidden from the docs, as it is not part of the engine
//! API and may change with the lab.

#[cfg(feature = "headless")]
use std::sync::Arc;

pub use crate::passes::ao_kernel::KernelCode;
#[cfg(feature = "headless")]
use crate::{
    error::Result,
    headless::{Frame, Mesh},
    settings::method::Method,
    settings::normals::NormalEncoding,
    settings::{AoSettings, FrameSettings},
    vk::Context,
};

/// [`Frame::new`], with `code` choosing what runs in each method's kernel slot from the
/// method, the normal encoding its kernel reads (`None`: it reconstructs normals) and whether
/// it writes bent normals.
///
/// # Safety
/// Each [`KernelCode`]'s SPIR-V declares the bindings, push-constant block and
/// specialization constants of the method's own kernel (its push-constant size is checked,
/// its bindings are not): other code can make the GPU read or write out of bounds.
#[cfg(feature = "headless")]
pub unsafe fn frame_with_code(
    ctx: &Arc<Context>,
    mesh: &Mesh,
    settings: FrameSettings,
    ao_settings: AoSettings,
    code: impl Fn(Method, Option<NormalEncoding>, bool) -> Result<KernelCode>,
) -> Result<Frame> {
    Frame::with_code(ctx, mesh, settings, ao_settings, code)
}
