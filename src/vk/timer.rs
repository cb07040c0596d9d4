//! GPU time per named pass from timestamp queries. A pass is named by a label of the
//! caller's type (the AO chain's is its pass identity), which the timer only copies, prints
//! in messages and hands back with the times.
//!
//! Raw timestamps are masked to the queue family's `timestampValidBits` before subtracting
//! (the upper bits are undefined), and scaled by the device's `timestampPeriod`.
//!
//! Open a pass's scope before recording its barriers, so the scope measures barrier plus
//! pass. On lavapipe this is what makes the figures true: it takes a timestamp only when it
//! next flushes, and runs a compute dispatch at once, so an opening timestamp recorded right
//! before a dispatch would be taken after it, and the pass would read as almost nothing; the
//! barrier flushes first.

use std::sync::Arc;

use ash::vk;

use super::barrier::legacy_sync::write_timestamp;
use super::context::Context;
use crate::error::{Error, Result};

/// GPU time of one pass.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PassTime<L> {
    /// The pass, as given to [`Timer::begin`] (reported under `name`).
    #[serde(rename = "name")]
    pub pass: L,
    /// GPU time in milliseconds.
    pub ms: f64,
}

/// Median, minimum and maximum of a set of times, milliseconds.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TimeStats {
    /// Median (the mean of the middle two for an even count).
    pub ms: f64,
    /// Fastest, milliseconds.
    pub min_ms: f64,
    /// Slowest, milliseconds.
    pub max_ms: f64,
}

/// GPU time of one pass over several frames.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PassStats<L> {
    /// The pass (reported under `name`).
    #[serde(rename = "name")]
    pub pass: L,
    /// Its times over the frames.
    #[serde(flatten)]
    pub times: TimeStats,
}

/// Per-pass median, minimum and maximum over frames that timed the same passes in the same
/// order (the first frame's pass list names them).
pub fn summarize<L: Copy>(frames: &[Vec<PassTime<L>>]) -> Vec<PassStats<L>> {
    let Some(first) = frames.first() else {
        return Vec::new();
    };
    first
        .iter()
        .enumerate()
        .map(|(i, pass)| {
            let times: Vec<f64> = frames
                .iter()
                .filter_map(|f| f.get(i))
                .map(|p| p.ms)
                .collect();
            PassStats {
                pass: pass.pass,
                times: stats(&times),
            }
        })
        .collect()
}

/// Median (the mean of the middle two for an even count), minimum and maximum of `times`
/// (milliseconds); zeros for none.
pub fn stats(times: &[f64]) -> TimeStats {
    let mut sorted = times.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    let (ms, min_ms, max_ms) = match n {
        0 => (0.0, 0.0, 0.0),
        _ if n % 2 == 1 => (sorted[n / 2], sorted[0], sorted[n - 1]),
        _ => (
            0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
            sorted[0],
            sorted[n - 1],
        ),
    };
    TimeStats { ms, min_ms, max_ms }
}

/// A timestamp query pool with room for a fixed number of named scopes.
pub struct Timer<L> {
    ctx: Arc<Context>,
    pool: vk::QueryPool,
    capacity: u32,
    scopes: Vec<L>,
}

/// An open scope, closed by [`Timer::end`].
#[must_use]
pub struct Scope(u32);

/// Milliseconds between two raw timestamps of a counter with `valid_bits` bits ticking every
/// `period_ns` nanoseconds. A counter that wrapped between them is accounted for.
pub fn elapsed_ms(start: u64, end: u64, valid_bits: u32, period_ns: f64) -> f64 {
    let mask = if valid_bits >= 64 {
        u64::MAX
    } else {
        (1u64 << valid_bits) - 1
    };
    let ticks = (end & mask).wrapping_sub(start & mask) & mask;
    ticks as f64 * period_ns * 1e-6
}

impl<L: Copy + std::fmt::Display> Timer<L> {
    /// A pool for up to `capacity` scopes per frame (two timestamps each).
    pub fn new(ctx: &Arc<Context>, capacity: u32) -> Result<Timer<L>> {
        let info = vk::QueryPoolCreateInfo::default()
            .query_type(vk::QueryType::TIMESTAMP)
            .query_count(capacity * 2);
        // SAFETY: valid create info on a live device.
        let pool = unsafe { ctx.device.create_query_pool(&info, None) }
            .map_err(Error::vk("vkCreateQueryPool"))?;
        Ok(Timer {
            ctx: ctx.clone(),
            pool,
            capacity,
            scopes: Vec::new(),
        })
    }

    /// Resets the pool for a new frame; recorded before any scope.
    ///
    /// # Safety
    /// `cmd` is recording, outside a render pass instance, on this timer's device.
    pub unsafe fn reset(&mut self, cmd: vk::CommandBuffer) {
        self.scopes.clear();
        // SAFETY: per the function's contract.
        unsafe {
            self.ctx
                .device
                .cmd_reset_query_pool(cmd, self.pool, 0, self.capacity * 2)
        };
    }

    /// Opens a named scope: a timestamp once all earlier work has finished.
    ///
    /// # Safety
    /// As [`Self::reset`], after it in the same frame.
    pub unsafe fn begin(&mut self, cmd: vk::CommandBuffer, pass: L) -> Result<Scope> {
        let index = self.scopes.len() as u32;
        if index >= self.capacity {
            return Err(Error::Invariant(format!(
                "more than {} timed scopes in one frame (at {pass})",
                self.capacity
            )));
        }
        // SAFETY: per the function's contract; the label is closed by `end`.
        unsafe { self.ctx.begin_label(cmd, &pass.to_string()) };
        self.scopes.push(pass);
        // SAFETY: per the function's contract; the query was reset and is unused this frame.
        unsafe { self.write_timestamp(cmd, index * 2) };
        Ok(Scope(index))
    }

    /// Closes a scope: a timestamp once the scope's work has finished.
    ///
    /// # Safety
    /// As [`Self::begin`], with the scope that call returned.
    pub unsafe fn end(&mut self, cmd: vk::CommandBuffer, scope: Scope) {
        // SAFETY: per the function's contract; `begin` opened the scope's label.
        unsafe {
            self.write_timestamp(cmd, scope.0 * 2 + 1);
            self.ctx.end_label(cmd);
        }
    }

    /// A timestamp into query `query` once all earlier work has finished.
    ///
    /// # Safety
    /// `cmd` is recording on this device; the query was reset and is unused this frame.
    unsafe fn write_timestamp(&self, cmd: vk::CommandBuffer, query: u32) {
        let (device, sync2) = (&self.ctx.device, self.ctx.synchronization2());
        // SAFETY: per the function's contract.
        unsafe { write_timestamp(device, sync2, cmd, self.pool, query) };
    }

    /// The last frame's times if the GPU has written them all, without waiting.
    pub fn try_read(&self) -> Result<Option<Vec<PassTime<L>>>> {
        let count = self.scopes.len() * 2;
        if count == 0 {
            return Ok(Some(Vec::new()));
        }
        // Each query is followed by its availability word.
        let mut raw = vec![[0u64; 2]; count];
        // SAFETY: the queries were reset and written by recorded work; without WAIT the call
        // returns NOT_READY (not an error) when some are not yet available.
        let result = unsafe {
            (self.ctx.device.fp_v1_0().get_query_pool_results)(
                self.ctx.device.handle(),
                self.pool,
                0,
                count as u32,
                std::mem::size_of_val(raw.as_slice()),
                raw.as_mut_ptr().cast(),
                16,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WITH_AVAILABILITY,
            )
        };
        match result {
            vk::Result::SUCCESS => {}
            vk::Result::NOT_READY => return Ok(None),
            other => return Err(Error::vk("vkGetQueryPoolResults")(other)),
        }
        if raw.iter().any(|q| q[1] == 0) {
            return Ok(None);
        }
        let values: Vec<u64> = raw.iter().map(|q| q[0]).collect();
        Ok(Some(self.times(&values)))
    }

    fn times(&self, raw: &[u64]) -> Vec<PassTime<L>> {
        let info = self.ctx.info();
        self.scopes
            .iter()
            .zip(raw.chunks_exact(2))
            .map(|(&pass, pair)| PassTime {
                pass,
                ms: elapsed_ms(
                    pair[0],
                    pair[1],
                    info.timestamp_valid_bits,
                    info.timestamp_period_ns,
                ),
            })
            .collect()
    }

    /// The times of the last frame's scopes, in the order they were opened. Call after the
    /// frame's work has completed.
    pub fn read(&self) -> Result<Vec<PassTime<L>>> {
        let count = self.scopes.len() * 2;
        if count == 0 {
            return Ok(Vec::new());
        }
        let mut raw = vec![0u64; count];
        // SAFETY: the queries were written by a completed submission; WAIT makes the call
        // block until results are available, which they are.
        unsafe {
            self.ctx.device.get_query_pool_results(
                self.pool,
                0,
                &mut raw,
                vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
            )
        }
        .map_err(Error::vk("vkGetQueryPoolResults"))?;
        Ok(self.times(&raw))
    }
}

impl<L> Drop for Timer<L> {
    fn drop(&mut self) {
        // SAFETY: the pool was created on this device and no pending work uses it.
        unsafe { self.ctx.device.destroy_query_pool(self.pool, None) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summaries_take_the_median_and_the_extremes() {
        let frame = |a: f64, b: f64| {
            vec![
                PassTime {
                    pass: "prepass",
                    ms: a,
                },
                PassTime {
                    pass: "linear_depth",
                    ms: b,
                },
            ]
        };
        let stats = summarize(&[
            frame(3.0, 1.0),
            frame(1.0, 2.0),
            frame(2.0, 9.0),
            frame(5.0, 4.0),
        ]);
        assert_eq!(
            stats[0],
            PassStats {
                pass: "prepass",
                times: TimeStats {
                    ms: 2.5,
                    min_ms: 1.0,
                    max_ms: 5.0
                }
            }
        );
        assert_eq!(
            stats[1],
            PassStats {
                pass: "linear_depth",
                times: TimeStats {
                    ms: 3.0,
                    min_ms: 1.0,
                    max_ms: 9.0
                }
            }
        );
        assert!(summarize::<&str>(&[]).is_empty());
    }

    #[test]
    fn elapsed_scales_by_the_period() {
        assert!((elapsed_ms(1_000, 3_000_000, 64, 1.0) - 2.999).abs() < 1e-12);
        assert!((elapsed_ms(0, 1_000, 64, 52.08) - 0.05208).abs() < 1e-12);
    }

    #[test]
    fn undefined_high_bits_are_masked_away() {
        // 36 valid bits: garbage above them must not change the result.
        let garbage = 0xABCD_u64 << 40;
        assert!((elapsed_ms(garbage | 100, 600, 36, 1.0) - 500.0 * 1e-6).abs() < 1e-15);
    }

    #[test]
    fn a_wrapped_counter_still_gives_the_short_interval() {
        let top = (1u64 << 36) - 10;
        assert!((elapsed_ms(top, 20, 36, 1.0) - 30.0 * 1e-6).abs() < 1e-15);
    }
}
