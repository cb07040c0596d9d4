//! One file per pass. Each states what it reads and writes (as barrier-tracker accesses) and
//! records itself into a command buffer it is given.

pub mod ao_bindings;
pub mod ao_kernel;
pub mod blur;
pub mod controls;
pub mod denoise;
pub mod downsample;
pub mod linear_depth;
pub mod output;
pub mod temporal;
pub mod tile;
pub mod upsample;
