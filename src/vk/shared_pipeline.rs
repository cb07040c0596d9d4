//! Compute pipelines shared by every kernel of one context: built once per code, bindings
//! and constants, then reused by every object on the context, so that a second `EngineAo`
//! with the same settings, or settings the first one prepared, compiles nothing. Built
//! through the host's `VkPipelineCache` when it gave one, and counted
//! ([`Pipelines::created`]) so that "no compile here" is a number a test can check.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use ash::vk;

use super::checksum::fnv1a64;
use crate::error::{Error, Result};

/// What makes two pipelines the same: the code (its FNV-1a hash and length), the kinds of
/// its bindings, its push-constant size and its specialization constants.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PipelineKey {
    spirv_hash: u64,
    spirv_len: usize,
    bindings: Vec<vk::DescriptorType>,
    push_constant_size: u32,
    specialization: Vec<(u32, u32)>,
}

impl PipelineKey {
    /// The key of a pipeline of `spirv` with these bindings and constants.
    pub fn new(
        spirv: &[u8],
        bindings: Vec<vk::DescriptorType>,
        push_constant_size: u32,
        specialization: &[(u32, u32)],
    ) -> PipelineKey {
        PipelineKey {
            spirv_hash: fnv1a64(spirv),
            spirv_len: spirv.len(),
            bindings,
            push_constant_size,
            specialization: specialization.to_vec(),
        }
    }
}

/// A pipeline and the layouts it was made with, destroyed when its last user is.
pub struct SharedPipeline {
    device: ash::Device,
    /// Set 0's layout.
    pub set_layout: vk::DescriptorSetLayout,
    /// The pipeline layout.
    pub layout: vk::PipelineLayout,
    /// The pipeline.
    pub pipeline: vk::Pipeline,
}

impl SharedPipeline {
    /// Takes ownership of handles made on `device` (null ones are ignored on drop).
    pub fn new(device: &ash::Device) -> SharedPipeline {
        SharedPipeline {
            device: device.clone(),
            set_layout: vk::DescriptorSetLayout::null(),
            layout: vk::PipelineLayout::null(),
            pipeline: vk::Pipeline::null(),
        }
    }
}

impl Drop for SharedPipeline {
    fn drop(&mut self) {
        // SAFETY: no kernel uses the pipeline any more (each held an Arc), so no pending
        // work does either; null handles are ignored by Vulkan.
        unsafe {
            self.device.destroy_pipeline(self.pipeline, None);
            self.device.destroy_pipeline_layout(self.layout, None);
            self.device
                .destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}

/// A context's pipelines: built once per key and kept for the context's life.
pub struct Pipelines {
    cache: vk::PipelineCache,
    built: Mutex<Vec<(PipelineKey, Arc<SharedPipeline>)>>,
    created: AtomicU64,
}

impl Pipelines {
    /// None yet; pipelines are created through `cache` (the host's, or null).
    pub fn new(cache: vk::PipelineCache) -> Pipelines {
        Pipelines {
            cache,
            built: Mutex::new(Vec::new()),
            created: AtomicU64::new(0),
        }
    }

    /// The pipeline cache pipelines are created through (null: none).
    pub fn cache(&self) -> vk::PipelineCache {
        self.cache
    }

    /// How many pipelines this context has created (each key once).
    pub fn created(&self) -> u64 {
        self.created.load(Ordering::Relaxed)
    }

    /// The pipeline of `key`, built with `build` the first time (under the lock, so that
    /// two threads asking for one key build it once).
    pub fn get_or_build(
        &self,
        key: PipelineKey,
        build: impl FnOnce() -> Result<SharedPipeline>,
    ) -> Result<Arc<SharedPipeline>> {
        let mut built = self
            .built
            .lock()
            .map_err(|_| Error::Invariant("a thread panicked building a pipeline".into()))?;
        if let Some((_, pipeline)) = built.iter().find(|(k, _)| *k == key) {
            return Ok(pipeline.clone());
        }
        let pipeline = Arc::new(build()?);
        self.created.fetch_add(1, Ordering::Relaxed);
        built.push((key, pipeline.clone()));
        Ok(pipeline)
    }

    /// Lets go of every pipeline, each destroyed once no kernel holds it: the context does
    /// so when it is dropped (when no kernel is left), before its device.
    pub fn clear(&self) {
        // Even after a panic while building: the pipelines must go before the device.
        self.built
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_differ_by_code_bindings_and_constants() {
        let key = |code: &[u8], constant: u32| {
            PipelineKey::new(
                code,
                vec![vk::DescriptorType::STORAGE_IMAGE],
                16,
                &[(0, constant)],
            )
        };
        assert_eq!(key(b"abc", 1), key(b"abc", 1));
        assert_ne!(key(b"abc", 1), key(b"abd", 1));
        assert_ne!(key(b"abc", 1), key(b"abc", 2));
        assert_ne!(
            key(b"abc", 1),
            PipelineKey::new(b"abc", vec![], 16, &[(0, 1)])
        );
    }
}
