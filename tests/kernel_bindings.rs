//! The AO kernels' descriptor bindings and image formats, read from their SPIR-V, against
//! the host's side: the layout `src/passes/ao_bindings.rs` gives the kernel of every method
//! (with and without a normal image and bent normals, as `KernelCode::for_method` picks
//! it), the formats the chain creates those images in, and the format qualifiers
//! `src/shader_constants.rs` hands the shaders. No device needed.

use ash::vk;
use vkao::chain::{AO_FORMAT, WEIGHT_FORMAT};
use vkao::passes::ao_bindings::{kernel_bindings, KernelBinding};
use vkao::passes::ao_kernel::{KernelCode, BENT_NORMAL_FORMAT};
use vkao::passes::linear_depth::LINEAR_DEPTH_FORMAT;
use vkao::settings::normals::NormalEncoding;
use vkao::shader_constants::{AO_IMAGE_FORMAT, WEIGHT_IMAGE_FORMAT};
use vkao::shaders;
use vkao::vk::pipeline::Binding;
use vkao::vk::spirv::{descriptor_bindings, image_format, DescriptorBinding, DescriptorKind};
use vkao::Method;

fn words(bytes: &[u8]) -> Vec<u32> {
    bytes
        .chunks_exact(4)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect()
}

/// The format the host creates `binding`'s image in, and the qualifier the shaders were
/// handed for it where the table holds one; `None` for the sampled normal image (any
/// colour format).
fn host_format(binding: KernelBinding) -> Option<(vk::Format, Option<&'static str>)> {
    match binding {
        KernelBinding::LinearDepth => Some((LINEAR_DEPTH_FORMAT, None)),
        KernelBinding::Output => Some((AO_FORMAT, Some(AO_IMAGE_FORMAT))),
        KernelBinding::Normals => None,
        KernelBinding::BentNormals | KernelBinding::BentBase => Some((BENT_NORMAL_FORMAT, None)),
        KernelBinding::Weight => Some((WEIGHT_FORMAT, Some(WEIGHT_IMAGE_FORMAT))),
    }
}

/// Checks one declared binding against the host's `(number, binding)`.
fn agree(what: &str, declared: &DescriptorBinding, (number, binding): (u32, KernelBinding)) {
    assert_eq!(
        (declared.set, declared.binding),
        (0, number),
        "{what}: {binding:?}"
    );
    match (binding.descriptor(), declared.kind) {
        (Binding::SampledImage, DescriptorKind::SampledImage) => {}
        (Binding::StorageImage, DescriptorKind::StorageImage(format)) => {
            let (qualifier, vk_format) = image_format(format)
                .unwrap_or_else(|| panic!("{what}: {binding:?} has SPIR-V format {format}"));
            let (host, table) = host_format(binding).expect("a storage image has a format");
            assert_eq!(vk_format, host, "{what}: {binding:?}");
            if let Some(table) = table {
                assert_eq!(qualifier, table, "{what}: {binding:?}");
            }
        }
        (host, spirv) => panic!("{what}: {binding:?} is {host:?} on the host, {spirv:?} in SPIR-V"),
    }
}

#[test]
fn every_kernel_declares_the_bindings_and_formats_the_host_binds() {
    let mut checked = 0;
    for method in Method::ALL {
        for encoding in [None, Some(NormalEncoding::Xyz)] {
            for bent_normals in [false, true] {
                let code = KernelCode::for_method(method, encoding, bent_normals).unwrap();
                let layout = kernel_bindings(
                    code.normals.is_some(),
                    code.bent_normals,
                    method.writes_weight(),
                );
                let declared = descriptor_bindings(&words(&code.spirv));
                let what = format!(
                    "{} (normals {}, bent normals {})",
                    method.name(),
                    code.normals.is_some(),
                    code.bent_normals
                );
                assert_eq!(declared.len(), layout.len(), "{what}: {declared:?}");
                for (declared, &host) in declared.iter().zip(&layout) {
                    agree(&what, declared, host);
                }
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 4 * Method::ALL.len());
}

#[test]
fn the_measurement_kernels_declare_a_subset_of_the_plain_kernels_bindings() {
    let plain = kernel_bindings(false, false, false);
    for (name, spirv) in [
        ("memory floor", shaders::MEMORY_FLOOR_COMP),
        ("arithmetic probe", shaders::ARITHMETIC_PROBE_COMP),
    ] {
        let declared = descriptor_bindings(&words(spirv));
        assert!(!declared.is_empty(), "{name}");
        for binding in &declared {
            let host = plain
                .iter()
                .find(|&&(number, _)| number == binding.binding)
                .unwrap_or_else(|| panic!("{name}: binding {binding:?} is not the kernels'"));
            agree(name, binding, *host);
        }
    }
}

#[test]
fn the_weight_binding_follows_every_other_and_only_weighted_methods_declare_it() {
    // gtao with a normal image and bent normals: depth, output, normals, bent, base, weight.
    let weighted: Vec<Method> = Method::ALL
        .into_iter()
        .filter(|m| m.writes_weight())
        .collect();
    assert!(!weighted.is_empty());
    for method in Method::ALL {
        let spec = method.spec();
        let Some([_, both]) = spec.bent_normal_shaders else {
            continue;
        };
        let declared = descriptor_bindings(&words(both));
        let last = declared.last().expect("bindings");
        match method.writes_weight() {
            true => assert_eq!((declared.len(), last.binding), (6, 5), "{method:?}"),
            false => assert_eq!(declared.len(), 5, "{method:?}"),
        }
    }
}
