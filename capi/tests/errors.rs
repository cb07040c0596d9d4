//! The C API's error contract, called from Rust as C would call it: NULL pointers and bad
//! values give VKAO_ERROR_INVALID_ARGUMENT with a message naming the problem, and change
//! nothing; the last error is per thread. (That a VKAO_NOT_READY result, which is no
//! failure, leaves the last error as it was needs an object: the C example checks it.)

use std::ffi::CStr;
use std::ptr;

use vkao_c::*;

fn last_error() -> String {
    // SAFETY: vkao_last_error returns a NUL-terminated string valid until the next failure
    // on this thread.
    unsafe { CStr::from_ptr(vkao_last_error()) }
        .to_string_lossy()
        .into_owned()
}

#[test]
fn null_pointers_and_bad_values_are_refused_with_a_message() {
    // SAFETY (whole test): every call passes NULL or valid pointers to local values.
    unsafe {
        assert_eq!(
            vkao_settings_default(ptr::null_mut()),
            VkaoResult::InvalidArgument
        );
        assert_eq!(last_error(), "out is NULL");
        let mut settings = std::mem::zeroed::<VkaoSettings>();
        assert_eq!(vkao_settings_default(&mut settings), VkaoResult::Success);
        assert_eq!((settings.method_count, settings.methods[0]), (1, 3));
        assert_eq!(
            (
                settings.gtao_slices,
                settings.gtao_steps,
                settings.blur_radius
            ),
            (1, 8, 4)
        );
        // Full resolution and the artistic controls off: the physical k_A.
        assert_eq!(settings.resolution, 0);
        assert_eq!(
            (
                settings.power,
                settings.intensity,
                settings.fade_near,
                settings.fade_far,
                settings.blur_sharpness
            ),
            (1.0, 1.0, 0.0, 0.0, 1.0)
        );

        let mut ao = ptr::null_mut();
        assert_eq!(
            vkao_ao_create(ptr::null_mut(), ptr::null(), &mut ao),
            VkaoResult::InvalidArgument
        );
        assert_eq!(last_error(), "context or desc is NULL");
        assert!(ao.is_null());
        assert_eq!(
            vkao_ao_set_settings(ptr::null_mut(), &settings),
            VkaoResult::InvalidArgument
        );
        assert_eq!(
            vkao_ao_record(ptr::null_mut(), ash::vk::CommandBuffer::null(), ptr::null()),
            VkaoResult::InvalidArgument
        );
        let (mut frame, mut count) = (0u64, 0u32);
        assert_eq!(
            vkao_ao_last_timings(ptr::null(), &mut frame, ptr::null_mut(), 0, &mut count),
            VkaoResult::InvalidArgument
        );
        let mut context = ptr::null_mut();
        assert_eq!(
            vkao_context_create(
                None,
                ash::vk::Instance::null(),
                ash::vk::PhysicalDevice::null(),
                ash::vk::Device::null(),
                0,
                ptr::null(),
                &mut context,
            ),
            VkaoResult::InvalidArgument
        );
        assert_eq!(last_error(), "get_instance_proc_addr is NULL");
        assert!(context.is_null());
        assert_eq!(
            vkao_ao_prepare(ptr::null_mut(), &settings, 1),
            VkaoResult::InvalidArgument
        );
        assert_eq!(last_error(), "ao is NULL");
        assert_eq!(vkao_context_pipelines_created(ptr::null()), 0);
        assert_eq!(
            vkao_ao_memory_images(ptr::null(), ptr::null(), ptr::null_mut(), 0, &mut count),
            VkaoResult::InvalidArgument
        );
        assert_eq!(last_error(), "context or desc is NULL");
        // Destroying NULL is nothing.
        vkao_ao_destroy(ptr::null_mut());
        vkao_context_destroy(ptr::null_mut());
        assert_eq!(vkao_struct_size(ptr::null()), 0);
    }
}

#[test]
fn the_last_error_belongs_to_the_thread_that_failed() {
    // SAFETY: NULL is a valid argument to every call here.
    unsafe {
        assert_eq!(
            vkao_settings_default(ptr::null_mut()),
            VkaoResult::InvalidArgument
        );
    }
    let other = std::thread::spawn(last_error).join().unwrap();
    assert_eq!(other, "");
    assert_eq!(last_error(), "out is NULL");
}

#[test]
fn a_default_frame_input_holds_identities_and_the_last_error_lasts_until_the_next_failure() {
    // SAFETY (whole test): every call passes NULL or valid pointers to local values.
    unsafe {
        let mut input = std::mem::zeroed::<VkaoFrameInput>();
        assert_eq!(
            vkao_frame_input_default(ptr::null_mut()),
            VkaoResult::InvalidArgument
        );
        assert_eq!(last_error(), "out is NULL");
        // A call that succeeds leaves the last failure's message.
        assert_eq!(vkao_frame_input_default(&mut input), VkaoResult::Success);
        assert_eq!(last_error(), "out is NULL");
        let identity3 = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        assert_eq!(input.normals_to_view, identity3);
        let identity4: Vec<f32> = (0..16)
            .map(|i| if i % 5 == 0 { 1.0 } else { 0.0 })
            .collect();
        assert_eq!(input.previous_from_current.to_vec(), identity4);
        assert!(input.normals_state.is_null() && input.motion_vectors_state.is_null());
        // No jitter and the whole image (no dynamic-resolution extent) by default.
        assert_eq!(input.jitter, [0.0; 2]);
        assert_eq!((input.extent.width, input.extent.height), (0, 0));
        // Recording views without an object or without inputs: refused with a message.
        let cmd = ash::vk::CommandBuffer::null();
        assert_eq!(
            vkao_ao_record_views(ptr::null_mut(), cmd, &input, 1),
            VkaoResult::InvalidArgument
        );
        assert_eq!(last_error(), "ao is NULL");
        // A null physical device is refused before any Vulkan call.
        unsafe extern "system" fn no_loader(
            _: ash::vk::Instance,
            _: *const std::ffi::c_char,
        ) -> ash::vk::PFN_vkVoidFunction {
            None
        }
        let mut context = ptr::null_mut();
        use ash::vk::Handle;
        let result = vkao_context_create(
            Some(no_loader),
            ash::vk::Instance::from_raw(1),
            ash::vk::PhysicalDevice::null(),
            ash::vk::Device::from_raw(1),
            0,
            ptr::null(),
            &mut context,
        );
        assert_eq!(result, VkaoResult::InvalidArgument);
        assert_eq!(
            last_error(),
            "instance, physical_device or device is VK_NULL_HANDLE"
        );
        assert!(context.is_null());
    }
}
