//! The per-frame noise: how a frame index turns the kernels' fixed 4 x 4 pattern of
//! rotations and step offsets, so that a temporal filter (the host's TAA, or an accumulation
//! of successive frames) averages over more directions and distances than one frame takes.
//!
//! Frame `i` offsets every pixel's rotation by `fract(i a1)` of a whole turn (so that over
//! frames each pixel sees every direction, not only those of its cell of the pattern) and the
//! step jitter and sample distances by `fract(i a2)`, with `(a1, a2)` the R2
//! sequence's constants (Roberts 2018, the plastic number's reciprocal and its square, as
//! XeGTAO's `NoiseIndex` uses): successive offsets are spread evenly in both dimensions for
//! any number of frames, with no period to tune. Frame 0 offsets nothing, so it is the fixed
//! pattern exactly.

/// 1 / g and 1 / g^2 for the plastic number g (the root of x^3 = x + 1).
const R2: [f64; 2] = [0.754_877_666_246_692_8, 0.569_840_290_998_053_3];

/// The noise of one frame: `(rotation, jitter)` offsets, each in [0, 1).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FrameNoise {
    /// Added to every pixel's rotation, in whole turns.
    pub rotation: f32,
    /// Added (modulo 1) to the step jitter and the sample distances.
    pub jitter: f32,
}

impl FrameNoise {
    /// The noise of frame `index` (0: none).
    pub fn of_frame(index: u32) -> FrameNoise {
        // In f64, so that the offsets stay evenly spread up to the last index.
        let offset = |a: f64| {
            let value = (f64::from(index) * a).fract() as f32;
            // An f64 just below 1 can round up to 1.0 in f32: keep the offset in [0, 1).
            if value >= 1.0 {
                0.0
            } else {
                value
            }
        };
        FrameNoise {
            rotation: offset(R2[0]),
            jitter: offset(R2[1]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_zero_is_the_fixed_pattern() {
        assert_eq!(FrameNoise::of_frame(0), FrameNoise::default());
    }

    #[test]
    fn offsets_stay_in_the_unit_interval_and_fill_it_evenly() {
        // Any 16 successive frames leave no gap between rotation offsets wider than a
        // quarter of [0, 1) (a Kronecker sequence's gaps take at most three sizes, here
        // about 1 / 16 to 3.3 / 16).
        for start in [0u32, 1, 1000, u32::MAX - 16] {
            let mut offsets: Vec<f32> = (start..start + 16)
                .map(|i| FrameNoise::of_frame(i).rotation)
                .collect();
            assert!(offsets.iter().all(|o| (0.0..1.0).contains(o)));
            offsets.sort_by(f32::total_cmp);
            let widest_gap = offsets
                .windows(2)
                .map(|w| w[1] - w[0])
                .chain([1.0 - offsets[15] + offsets[0]])
                .fold(0.0f32, f32::max);
            assert!(widest_gap < 0.25, "frames {start}..: gap {widest_gap}");
        }
    }
}
