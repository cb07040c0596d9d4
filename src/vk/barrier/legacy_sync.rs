//! Barriers and timestamps for a host device without `synchronization2`: the tracker's
//! sync2 terms translated into Vulkan 1.0's `vkCmdPipelineBarrier` and
//! `vkCmdWriteTimestamp`, so that an engine need not enable the feature for vkao.
//!
//! The translation is conservative where 1.0 has no exact term: a sync2-only stage bit
//! becomes the 1.0 stages that contain it (COPY and BLIT become TRANSFER, an unknown one
//! ALL_COMMANDS), the sampled and storage read and write bits become SHADER_READ and
//! SHADER_WRITE, and READ_ONLY_OPTIMAL (a sync2 layout) becomes GENERAL, which every image
//! usage allows. One 1.0 barrier command takes one pair of stage masks, so a batch's
//! barriers share the union of their stages: a batch waits for a little more than sync2
//! would, never less.

use ash::vk;

use super::BarrierBatch;

/// The stage and access bits Vulkan 1.0 defines (TOP_OF_PIPE to ALL_COMMANDS, and
/// INDIRECT_COMMAND_READ to MEMORY_WRITE): bits 0 to 16 in both.
const CORE_BITS: u64 = 0x1_FFFF;

/// The Vulkan 1.0 stages of sync2 stages, as the source (`src`) or destination of a
/// dependency: none at all is TOP_OF_PIPE as a source and BOTTOM_OF_PIPE as a destination.
pub fn stages(stages: vk::PipelineStageFlags2, src: bool) -> vk::PipelineStageFlags {
    use vk::PipelineStageFlags as S1;
    use vk::PipelineStageFlags2 as S2;
    if stages.is_empty() {
        return if src {
            S1::TOP_OF_PIPE
        } else {
            S1::BOTTOM_OF_PIPE
        };
    }
    // Vulkan 1.0's own bits mean the same in both (ALL_TRANSFER is TRANSFER); any other
    // bit is sync2's or an extension's.
    let low = S1::from_raw((stages.as_raw() & CORE_BITS) as u32);
    let high = S2::from_raw(stages.as_raw() & !CORE_BITS);
    let transfer = S2::COPY | S2::RESOLVE | S2::BLIT | S2::CLEAR;
    let vertex_input = S2::INDEX_INPUT | S2::VERTEX_ATTRIBUTE_INPUT;
    let mut result = low;
    if high.intersects(transfer) {
        result |= S1::TRANSFER;
    }
    if high.intersects(vertex_input) {
        result |= S1::VERTEX_INPUT;
    }
    if high.intersects(S2::PRE_RASTERIZATION_SHADERS) {
        result |= S1::VERTEX_SHADER | S1::GEOMETRY_SHADER;
    }
    if !(high & !(transfer | vertex_input | S2::PRE_RASTERIZATION_SHADERS)).is_empty() {
        result |= S1::ALL_COMMANDS;
    }
    result
}

/// The Vulkan 1.0 access flags of sync2 access flags.
pub fn access(access: vk::AccessFlags2) -> vk::AccessFlags {
    use vk::AccessFlags as A1;
    use vk::AccessFlags2 as A2;
    let low = A1::from_raw((access.as_raw() & CORE_BITS) as u32);
    let high = A2::from_raw(access.as_raw() & !CORE_BITS);
    let reads = A2::SHADER_SAMPLED_READ | A2::SHADER_STORAGE_READ;
    let mut result = low;
    if high.intersects(reads) {
        result |= A1::SHADER_READ;
    }
    if high.intersects(A2::SHADER_STORAGE_WRITE) {
        result |= A1::SHADER_WRITE;
    }
    if !(high & !(reads | A2::SHADER_STORAGE_WRITE)).is_empty() {
        result |= A1::MEMORY_READ | A1::MEMORY_WRITE;
    }
    result
}

/// The layout a Vulkan 1.0 device uses for `layout`: GENERAL for the sync2-only
/// READ_ONLY_OPTIMAL, the same layout otherwise.
pub fn layout(layout: vk::ImageLayout) -> vk::ImageLayout {
    match layout {
        vk::ImageLayout::READ_ONLY_OPTIMAL => vk::ImageLayout::GENERAL,
        other => other,
    }
}

/// Records a timestamp into `query` of `pool` once all earlier work has finished: sync2's
/// ALL_COMMANDS, or Vulkan 1.0's BOTTOM_OF_PIPE on a device without synchronization2 (the
/// same point: every earlier command has completed).
///
/// # Safety
/// `cmd` is recording on `device`; the query was reset and is unused since.
pub unsafe fn write_timestamp(
    device: &ash::Device,
    synchronization2: bool,
    cmd: vk::CommandBuffer,
    pool: vk::QueryPool,
    query: u32,
) {
    // SAFETY: per the function's contract.
    unsafe {
        if synchronization2 {
            let stage = vk::PipelineStageFlags2::ALL_COMMANDS;
            device.cmd_write_timestamp2(cmd, stage, pool, query);
        } else {
            let stage = vk::PipelineStageFlags::BOTTOM_OF_PIPE;
            device.cmd_write_timestamp(cmd, stage, pool, query);
        }
    }
}

/// Records `batch` as one `vkCmdPipelineBarrier`.
///
/// # Safety
/// `cmd` is recording on `device`, and every handle in the batch is alive.
pub unsafe fn record(device: &ash::Device, cmd: vk::CommandBuffer, batch: &BarrierBatch) {
    let (mut src, mut dst) = (
        vk::PipelineStageFlags::empty(),
        vk::PipelineStageFlags::empty(),
    );
    let images: Vec<vk::ImageMemoryBarrier> = batch
        .images
        .iter()
        .map(|b| {
            src |= stages(b.src_stage_mask, true);
            dst |= stages(b.dst_stage_mask, false);
            vk::ImageMemoryBarrier::default()
                .src_access_mask(access(b.src_access_mask))
                .dst_access_mask(access(b.dst_access_mask))
                .old_layout(layout(b.old_layout))
                .new_layout(layout(b.new_layout))
                .src_queue_family_index(b.src_queue_family_index)
                .dst_queue_family_index(b.dst_queue_family_index)
                .image(b.image)
                .subresource_range(b.subresource_range)
        })
        .collect();
    let buffers: Vec<vk::BufferMemoryBarrier> = batch
        .buffers
        .iter()
        .map(|b| {
            src |= stages(b.src_stage_mask, true);
            dst |= stages(b.dst_stage_mask, false);
            vk::BufferMemoryBarrier::default()
                .src_access_mask(access(b.src_access_mask))
                .dst_access_mask(access(b.dst_access_mask))
                .src_queue_family_index(b.src_queue_family_index)
                .dst_queue_family_index(b.dst_queue_family_index)
                .buffer(b.buffer)
                .offset(b.offset)
                .size(b.size)
        })
        .collect();
    // SAFETY: per the function's contract; the barrier arrays outlive the call.
    unsafe {
        device.cmd_pipeline_barrier(
            cmd,
            src,
            dst,
            vk::DependencyFlags::empty(),
            &[],
            &buffers,
            &images,
        )
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use vk::AccessFlags as A1;
    use vk::AccessFlags2 as A2;
    use vk::PipelineStageFlags as S1;
    use vk::PipelineStageFlags2 as S2;

    #[test]
    fn stages_keep_their_meaning_or_widen() {
        assert_eq!(stages(S2::COMPUTE_SHADER, true), S1::COMPUTE_SHADER);
        assert_eq!(stages(S2::ALL_TRANSFER, false), S1::TRANSFER);
        assert_eq!(stages(S2::COPY | S2::BLIT, true), S1::TRANSFER);
        assert_eq!(stages(S2::NONE, true), S1::TOP_OF_PIPE);
        assert_eq!(stages(S2::NONE, false), S1::BOTTOM_OF_PIPE);
        let both = S2::EARLY_FRAGMENT_TESTS | S2::LATE_FRAGMENT_TESTS;
        assert_eq!(
            stages(both, true),
            S1::EARLY_FRAGMENT_TESTS | S1::LATE_FRAGMENT_TESTS
        );
        assert_eq!(
            stages(S2::VIDEO_DECODE_KHR, true),
            S1::ALL_COMMANDS,
            "an unknown sync2 stage waits for everything"
        );
    }

    #[test]
    fn shader_read_and_write_bits_fold_into_their_vulkan_1_0_terms() {
        assert_eq!(access(A2::SHADER_SAMPLED_READ), A1::SHADER_READ);
        assert_eq!(
            access(A2::SHADER_STORAGE_READ | A2::SHADER_STORAGE_WRITE),
            A1::SHADER_READ | A1::SHADER_WRITE
        );
        assert_eq!(access(A2::TRANSFER_WRITE), A1::TRANSFER_WRITE);
        assert_eq!(access(A2::NONE), A1::empty());
        assert_eq!(
            layout(vk::ImageLayout::READ_ONLY_OPTIMAL),
            vk::ImageLayout::GENERAL
        );
        assert_eq!(
            layout(vk::ImageLayout::TRANSFER_SRC_OPTIMAL),
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL
        );
    }
}
