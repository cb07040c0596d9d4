//! The Khronos validation layer's messages: counted, kept and optionally echoed.

use std::ffi::{c_void, CStr};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use ash::vk;

/// The name of the Khronos validation layer.
pub const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// Every warning and error the validation layer delivered.
#[derive(Debug, Default)]
pub struct ValidationLog {
    warnings: AtomicUsize,
    errors: AtomicUsize,
    messages: Mutex<Vec<String>>,
    echo: bool,
}

impl ValidationLog {
    /// An empty log; with `echo`, each message is also printed to stderr as it arrives.
    pub fn new(echo: bool) -> Self {
        ValidationLog {
            echo,
            ..Default::default()
        }
    }

    /// How many warnings the layer delivered.
    pub fn warnings(&self) -> usize {
        self.warnings.load(Ordering::Relaxed)
    }

    /// How many errors the layer delivered.
    pub fn errors(&self) -> usize {
        self.errors.load(Ordering::Relaxed)
    }

    /// The messages so far, each as `severity: text`.
    pub fn messages(&self) -> Vec<String> {
        self.messages.lock().map(|m| m.clone()).unwrap_or_default()
    }

    fn record(&self, severity: vk::DebugUtilsMessageSeverityFlagsEXT, text: &str) {
        let label = if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
            self.errors.fetch_add(1, Ordering::Relaxed);
            "validation error"
        } else {
            self.warnings.fetch_add(1, Ordering::Relaxed);
            "validation warning"
        };
        let line = format!("{label}: {text}");
        if self.echo {
            eprintln!("{line}");
        }
        if let Ok(mut messages) = self.messages.lock() {
            messages.push(line);
        }
    }
}

/// The messenger settings: warnings and errors of every message type, into `log`.
pub fn messenger_info(log: &ValidationLog) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(
            vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
        )
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(on_message))
        .user_data(log as *const ValidationLog as *mut c_void)
}

/// # Safety
/// Called by the layer with `user_data` set by [`messenger_info`] to a `ValidationLog` that
/// the context keeps alive (in an Arc, at a fixed address) until after the messenger is
/// destroyed.
unsafe extern "system" fn on_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    _types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user_data: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: see the function's contract; the layer passes valid callback data or null.
    let (log, data) = unsafe { (&*(user_data as *const ValidationLog), data.as_ref()) };
    let text = data
        .filter(|d| !d.p_message.is_null())
        .map(|d| {
            // SAFETY: p_message is a NUL-terminated string owned by the layer for this call.
            unsafe { CStr::from_ptr(d.p_message) }
                .to_string_lossy()
                .into_owned()
        })
        .unwrap_or_default();
    log.record(severity, &text);
    vk::FALSE
}
