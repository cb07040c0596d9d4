//! How much memory a scene's geometry may take once read and placed, decided before any of
//! it is allocated.
//!
//! By default the smaller of [`GeometryBudget::CEILING`] and half the memory the host has
//! available now, or what `ulimit -v` leaves the process to map (the other half is for
//! the frame, the reference's ray-tracing structure and everything else): a small file asking for more is refused in one line, however
//! much memory the machine has. A user who means it gives the budget instead
//! (`--max-scene-gib`). The device's share is checked later, against its heaps, by the
//! frame's estimate.

/// A limit on a scene's geometry bytes, and where it came from (for its message).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeometryBudget {
    /// The most bytes the geometry may take.
    pub bytes: u64,
    origin: Origin,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Origin {
    /// The ceiling, the host's available memory being larger or unknown.
    Ceiling,
    /// Half of what the host reported available (its bytes).
    Host(u64),
    /// Given by the user.
    Given,
}

impl GeometryBudget {
    /// The default budget's ceiling (4 GiB).
    pub const CEILING: u64 = 4 << 30;

    /// The default on this host: the smaller of [`Self::CEILING`] and half the memory
    /// available now (Linux's `MemAvailable`; the ceiling where it cannot be read).
    pub fn for_this_host() -> GeometryBudget {
        Self::for_available(host_available_bytes())
    }

    /// The default for a host with `available` bytes free (`None`: unknown).
    pub fn for_available(available: Option<u64>) -> GeometryBudget {
        match available {
            Some(available) if available / 2 < Self::CEILING => GeometryBudget {
                bytes: available / 2,
                origin: Origin::Host(available),
            },
            _ => GeometryBudget {
                bytes: Self::CEILING,
                origin: Origin::Ceiling,
            },
        }
    }

    /// A budget of `gib` GiB the user gave (finite and positive: the flag checks it).
    pub fn given_gib(gib: f64) -> GeometryBudget {
        GeometryBudget {
            bytes: (gib * (1u64 << 30) as f64) as u64,
            origin: Origin::Given,
        }
    }

    /// Refuses a given budget larger than this process may map at all (`ulimit -v`): the
    /// scene would abort the process instead of being refused.
    pub fn check_mappable(&self) -> Result<(), String> {
        match (address_space_limit(), address_space_left()) {
            (Some(limit), Some(left)) if self.bytes > left => Err(format!(
                "--max-scene-gib {} is more than this process may still map (ulimit -v \
                 allows {}, {} of it left)",
                format_gib(self.bytes).trim_end_matches(" GiB"),
                format_gib(limit),
                format_gib(left)
            )),
            _ => Ok(()),
        }
    }

    /// Says what the budget is, to end a refusal: "the 4 GiB vkao allows ... (--max-scene-gib
    /// raises it)".
    pub fn describe(&self) -> String {
        let gib = format_gib(self.bytes);
        match self.origin {
            Origin::Ceiling => format!(
                "the {gib} vkao allows a scene's geometry by default (--max-scene-gib raises it)"
            ),
            Origin::Host(available) => format!(
                "the {gib} vkao allows a scene's geometry here, half the {} this process may \
                 still take (--max-scene-gib raises it)",
                format_gib(available)
            ),
            Origin::Given => format!("the {gib} --max-scene-gib allows a scene's geometry"),
        }
    }
}

/// `bytes` in GiB, as "4 GiB" or "1.5 GiB" (three significant figures at most).
fn format_gib(bytes: u64) -> String {
    let gib = bytes as f64 / (1u64 << 30) as f64;
    let text = if gib >= 100.0 {
        format!("{gib:.0}")
    } else if gib >= 0.01 {
        format!("{:.3}", gib)
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    } else {
        format!("{gib:.2e}")
    };
    format!("{text} GiB")
}

/// What this process may still take, in bytes: what Linux reports as available
/// (`MemAvailable` in `/proc/meminfo`), capped by what the process's address-space limit
/// (`ulimit -v`) leaves of it, where either is known.
pub fn host_available_bytes() -> Option<u64> {
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok();
    let available = meminfo.as_deref().and_then(parse_mem_available);
    match (available, address_space_left()) {
        (Some(a), Some(l)) => Some(a.min(l)),
        (a, l) => a.or(l),
    }
}

/// What the address-space limit leaves: the limit less what the process maps now
/// (`VmSize` in `/proc/self/status`; the whole limit where that cannot be read).
fn address_space_left() -> Option<u64> {
    let limit = address_space_limit()?;
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let mapped = parse_kib_field(&status, "VmSize:").unwrap_or(0);
    Some(limit.saturating_sub(mapped))
}

/// The soft limit on this process's address space, where there is one.
fn address_space_limit() -> Option<u64> {
    let mut limit = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit writes the limit into `limit`, a valid rlimit.
    let known = unsafe { libc::getrlimit(libc::RLIMIT_AS, &mut limit) } == 0;
    (known && limit.rlim_cur != libc::RLIM_INFINITY).then_some(limit.rlim_cur)
}

fn parse_mem_available(meminfo: &str) -> Option<u64> {
    parse_kib_field(meminfo, "MemAvailable:")
}

/// The bytes of a `NAME: N kB` line of a /proc file.
fn parse_kib_field(text: &str, name: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with(name))?;
    let mut words = line.split_whitespace().skip(1);
    let kib: u64 = words.next()?.parse().ok()?;
    (words.next() == Some("kB")).then_some(kib.saturating_mul(1024))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_is_half_the_available_memory_below_the_ceiling() {
        let small = GeometryBudget::for_available(Some(3 << 30));
        assert_eq!(small.bytes, 3 << 29);
        assert_eq!(
            small.describe(),
            "the 1.5 GiB vkao allows a scene's geometry here, half the 3 GiB this process may \
             still take (--max-scene-gib raises it)"
        );
        for plenty in [Some(64 << 30), Some(8 << 30), None] {
            let budget = GeometryBudget::for_available(plenty);
            assert_eq!(budget.bytes, GeometryBudget::CEILING);
            assert_eq!(
                budget.describe(),
                "the 4 GiB vkao allows a scene's geometry by default (--max-scene-gib raises it)"
            );
        }
        let given = GeometryBudget::given_gib(0.5);
        assert_eq!(given.bytes, 1 << 29);
        assert_eq!(
            given.describe(),
            "the 0.5 GiB --max-scene-gib allows a scene's geometry"
        );
        assert_eq!(
            GeometryBudget::given_gib(1e-6).describe(),
            "the 9.99e-7 GiB --max-scene-gib allows a scene's geometry"
        );
    }

    #[test]
    fn mem_available_is_read_in_kibibytes() {
        let meminfo = "MemTotal:       24000000 kB\nMemFree:  100 kB\nMemAvailable:   2048 kB\n";
        assert_eq!(parse_mem_available(meminfo), Some(2 << 20));
        assert_eq!(parse_mem_available("MemAvailable: 12\n"), None);
        assert_eq!(parse_mem_available("MemTotal: 1 kB\n"), None);
        assert!(host_available_bytes().is_some_and(|b| b > 0));
    }
}
