//! The CPU a run measured on. Under a software Vulkan (lavapipe) the device string names
//! only LLVM and the vector width, identical on very different processors, so every
//! document records the CPU beside the device and `--baseline` warns when it changed.
//!
//! Read from Linux's `/proc/cpuinfo` (the first processor's entry): vendor, family, model
//! and name on x86 (`vendor_id`, `cpu family`, `model`, `model name`), implementer, part
//! and variant on Arm; and the vector extensions among its flags that a software
//! rasterizer's code generation depends on. Elsewhere each field is `unknown` and the list
//! empty.

use serde::{Deserialize, Serialize};

/// A CPU as a document records it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Cpu {
    /// The vendor (`GenuineIntel`, `AuthenticAMD`, an Arm implementer code).
    pub vendor: String,
    /// The family (x86 `cpu family`; Arm `CPU architecture`).
    pub family: String,
    /// The model (x86 `model`; Arm `CPU part`).
    pub model: String,
    /// The marketing name (`model name`), where the system gives one.
    pub name: String,
    /// The hardware threads this process may use.
    pub threads: usize,
    /// The vector extensions it has, of [`VECTOR_EXTENSIONS`], in that order.
    pub vector_extensions: Vec<String>,
}

/// The vector extensions a CPU is described by, as Linux names them: x86's from SSE4.2 to
/// AVX-512's subsets, Arm's NEON (`asimd`) and SVE.
pub const VECTOR_EXTENSIONS: &[&str] = &[
    "sse4_2",
    "avx",
    "avx2",
    "fma",
    "avx512f",
    "avx512dq",
    "avx512cd",
    "avx512bw",
    "avx512vl",
    "avx512_vnni",
    "avx512_bf16",
    "avx512_fp16",
    "avx_vnni",
    "asimd",
    "sve",
    "sve2",
];

const UNKNOWN: &str = "unknown";

impl Cpu {
    /// The CPU this process runs on.
    pub fn this_machine() -> Cpu {
        let threads = std::thread::available_parallelism().map_or(0, |n| n.get());
        match std::fs::read_to_string("/proc/cpuinfo") {
            Ok(text) => Cpu::from_cpuinfo(&text, threads),
            Err(_) => Cpu::from_cpuinfo("", threads),
        }
    }

    /// The CPU `/proc/cpuinfo`'s `text` describes (its first processor).
    pub fn from_cpuinfo(text: &str, threads: usize) -> Cpu {
        let first = text.split("\n\n").next().unwrap_or_default();
        let field = |keys: &[&str]| {
            first
                .lines()
                .filter_map(|line| line.split_once(':'))
                .find(|(key, _)| keys.contains(&key.trim()))
                .map(|(_, value)| value.trim().to_string())
                .filter(|value| !value.is_empty())
        };
        let flags = field(&["flags", "Features"]).unwrap_or_default();
        let flags: Vec<&str> = flags.split_whitespace().collect();
        let vector_extensions = VECTOR_EXTENSIONS
            .iter()
            .filter(|e| flags.contains(e))
            .map(|e| e.to_string())
            .collect();
        let or_unknown = |value: Option<String>| value.unwrap_or_else(|| UNKNOWN.to_string());
        Cpu {
            vendor: or_unknown(field(&["vendor_id", "CPU implementer"])),
            family: or_unknown(field(&["cpu family", "CPU architecture"])),
            model: or_unknown(field(&["model", "CPU part"])),
            name: or_unknown(field(&["model name"])),
            threads,
            vector_extensions,
        }
    }

    /// One line: `AMD EPYC (AuthenticAMD family 26 model 2; avx2 avx512f ...; 2 threads)`.
    pub fn describe(&self) -> String {
        format!(
            "{} ({} family {} model {}; {}; {} threads)",
            self.name,
            self.vendor,
            self.family,
            self.model,
            if self.vector_extensions.is_empty() {
                "no vector extension known".to_string()
            } else {
                self.vector_extensions.join(" ")
            },
            self.threads
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const EPYC: &str = "processor\t: 0\nvendor_id\t: AuthenticAMD\ncpu family\t: 26\n\
        model\t\t: 2\nmodel name\t: AMD EPYC\nflags\t\t: fpu sse4_1 sse4_2 avx avx2 fma \
        avx512f avx512bw avx512vl avx512_vnni avx_vnni\n\nprocessor\t: 1\nvendor_id\t: Other\n";

    #[test]
    fn an_x86_entry_gives_its_vendor_family_model_name_and_vector_extensions() {
        let cpu = Cpu::from_cpuinfo(EPYC, 2);
        assert_eq!(
            cpu,
            Cpu {
                vendor: "AuthenticAMD".into(),
                family: "26".into(),
                model: "2".into(),
                name: "AMD EPYC".into(),
                threads: 2,
                vector_extensions: ["sse4_2", "avx", "avx2", "fma", "avx512f", "avx512bw"]
                    .into_iter()
                    .chain(["avx512vl", "avx512_vnni", "avx_vnni"])
                    .map(String::from)
                    .collect(),
            }
        );
        assert_eq!(
            cpu.describe(),
            "AMD EPYC (AuthenticAMD family 26 model 2; sse4_2 avx avx2 fma avx512f avx512bw \
             avx512vl avx512_vnni avx_vnni; 2 threads)"
        );
    }

    #[test]
    fn an_arm_entry_and_no_entry_are_described_too() {
        let arm = "processor\t: 0\nFeatures\t: fp asimd evtstrm sve\nCPU implementer\t: 0x41\n\
                   CPU architecture: 8\nCPU part\t: 0xd0c\n";
        let cpu = Cpu::from_cpuinfo(arm, 4);
        assert_eq!(
            (cpu.vendor.as_str(), cpu.family.as_str(), cpu.model.as_str()),
            ("0x41", "8", "0xd0c")
        );
        assert_eq!(cpu.name, "unknown");
        assert_eq!(cpu.vector_extensions, ["asimd", "sve"]);
        let none = Cpu::from_cpuinfo("", 1);
        assert_eq!(
            none.describe(),
            "unknown (unknown family unknown model unknown; no vector extension known; 1 threads)"
        );
        assert_ne!(none, cpu);
    }

    #[test]
    fn this_machine_is_read() {
        let cpu = Cpu::this_machine();
        assert!(cpu.threads >= 1);
        if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
            assert_ne!(cpu.vendor, "unknown");
            assert!(cpu.vector_extensions.iter().any(|e| e == "avx"), "{cpu:?}");
        }
    }
}
