//! The AO kernels' descriptor bindings as the host lays them out: which image each binding
//! holds, at the number [`AoBindings`] gives it (`src/shader_constants.rs`, the table build.rs
//! hands the shaders as macros). [`crate::passes::ao_kernel::AoKernel`] binds its views in
//! this order; `tests/kernel_bindings.rs` checks it against every kernel's SPIR-V.

use crate::shader_constants::AoBindings;
use crate::vk::pipeline::Binding;

/// One of an AO kernel's bindings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KernelBinding {
    /// Linear depth (R32F storage, read).
    LinearDepth,
    /// The AO output (`crate::chain::AO_FORMAT` storage, written).
    Output,
    /// The normal image (sampled), for a kernel that reads one.
    Normals,
    /// The bent normals (`crate::passes::ao_kernel::BENT_NORMAL_FORMAT` storage, written),
    /// for a kernel that writes them.
    BentNormals,
    /// The normals the bent normals bend from (the same format), with them.
    BentBase,
    /// The weight image (`crate::chain::WEIGHT_FORMAT` storage, written), for a method that
    /// writes weights ([`crate::settings::method::MethodSpec::writes_weight`]).
    Weight,
}

impl KernelBinding {
    /// The descriptor it takes.
    pub fn descriptor(self) -> Binding {
        match self {
            KernelBinding::Normals => Binding::SampledImage,
            _ => Binding::StorageImage,
        }
    }
}

/// The bindings of a kernel that reads a normal image if `normals`, writes bent normals if
/// `bent_normals` and weights if `weight`, each with its number, in order of number.
pub fn kernel_bindings(
    normals: bool,
    bent_normals: bool,
    weight: bool,
) -> Vec<(u32, KernelBinding)> {
    let numbers = AoBindings::of(normals, bent_normals);
    let mut bindings = vec![
        (numbers.linear_depth, KernelBinding::LinearDepth),
        (numbers.output, KernelBinding::Output),
    ];
    if normals {
        bindings.push((numbers.normals, KernelBinding::Normals));
    }
    if bent_normals {
        bindings.push((numbers.bent_normals, KernelBinding::BentNormals));
        bindings.push((numbers.bent_base, KernelBinding::BentBase));
    }
    if weight {
        bindings.push((numbers.weight, KernelBinding::Weight));
    }
    bindings.sort_by_key(|&(number, _)| number);
    bindings
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_layout_numbers_its_bindings_from_zero_without_gaps() {
        for normals in [false, true] {
            for bent in [false, true] {
                for weight in [false, true] {
                    let layout = kernel_bindings(normals, bent, weight);
                    let numbers: Vec<u32> = layout.iter().map(|&(n, _)| n).collect();
                    let expected: Vec<u32> = (0..layout.len() as u32).collect();
                    assert_eq!(numbers, expected, "{normals} {bent} {weight}");
                }
            }
        }
        let all = kernel_bindings(true, true, true);
        assert_eq!(all[2], (2, KernelBinding::Normals));
        assert_eq!(all[5], (5, KernelBinding::Weight));
        assert_eq!(
            kernel_bindings(false, false, true)[2],
            (2, KernelBinding::Weight)
        );
    }
}
