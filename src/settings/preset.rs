//! Quality presets: sample counts of `ssao`/`hemi` and directions x steps of `hbao`/`gtao`.

use serde::Serialize;

use crate::error::{Error, Result};

/// Directions (slices for gtao) and steps per direction (per side for gtao).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct HorizonSteps {
    /// Directions (for gtao: slices) sampled around each pixel.
    pub directions: u32,
    /// Steps taken along each direction (for gtao: on each side of the slice).
    pub steps: u32,
}

impl HorizonSteps {
    /// `directions` x `steps`.
    pub const fn new(directions: u32, steps: u32) -> Self {
        HorizonSteps { directions, steps }
    }
}

/// A named quality level.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// The cheapest: 8 samples, HBAO 4 x 4, GTAO 1 x 4.
    Low,
    /// The default: 16 samples, HBAO 4 x 8, GTAO 1 x 8.
    Medium,
    /// 32 samples, HBAO 12 x 8, GTAO 2 x 12.
    High,
    /// The most expensive: 64 samples, HBAO 16 x 8, GTAO 4 x 16.
    Ultra,
}

/// What a preset sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Quality {
    /// Samples per pixel of `ssao` and `hemi`.
    pub samples: u32,
    /// Directions x steps of `hbao`.
    pub hbao: HorizonSteps,
    /// Slices x steps per side of `gtao`.
    pub gtao: HorizonSteps,
}

impl Quality {
    /// Every slot at `samples` points per pixel or `steps` horizons: what the bench and the
    /// stress matrix set, each frame's method then reading its own slot.
    pub const fn uniform(samples: u32, steps: HorizonSteps) -> Quality {
        Quality {
            samples,
            hbao: steps,
            gtao: steps,
        }
    }

    /// The slots of directions x steps (hbao's and gtao's), for what sets them all at once
    /// (the command line's `--directions` and `--steps`).
    pub fn horizons_mut(&mut self) -> [&mut HorizonSteps; 2] {
        [&mut self.hbao, &mut self.gtao]
    }
}

impl Preset {
    /// Every preset, cheapest first.
    pub const ALL: [Preset; 4] = [Preset::Low, Preset::Medium, Preset::High, Preset::Ultra];

    /// The lowercase name, as `--preset` takes it.
    pub fn name(self) -> &'static str {
        match self {
            Preset::Low => "low",
            Preset::Medium => "medium",
            Preset::High => "high",
            Preset::Ultra => "ultra",
        }
    }

    /// The preset of a [`Self::name`]; an error names the choices.
    pub fn parse(name: &str) -> Result<Preset> {
        Preset::ALL
            .into_iter()
            .find(|p| p.name() == name)
            .ok_or_else(|| {
                Error::invalid(
                    "preset",
                    format!("unknown preset `{name}` (choose from low, medium, high, ultra)"),
                )
            })
    }

    /// The settings of each level. Medium is the default: 16 samples, HBAO 4 directions x 8
    /// steps, GTAO 1 slice x 8 steps per side. With the blur and the 4 x 4 rotation
    /// pattern's 16 rotations, more directions or slices buy little and more steps buy
    /// accuracy (the sweep behind these counts is in docs/optimisation-log.md).
    pub fn quality(self) -> Quality {
        let (samples, hbao, gtao) = match self {
            Preset::Low => (8, HorizonSteps::new(4, 4), HorizonSteps::new(1, 4)),
            Preset::Medium => (16, HorizonSteps::new(4, 8), HorizonSteps::new(1, 8)),
            Preset::High => (32, HorizonSteps::new(12, 8), HorizonSteps::new(2, 12)),
            Preset::Ultra => (64, HorizonSteps::new(16, 8), HorizonSteps::new(4, 16)),
        };
        Quality {
            samples,
            hbao,
            gtao,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_parse_and_grow() {
        assert_eq!(Preset::parse("high").unwrap(), Preset::High);
        assert!(Preset::parse("max").is_err());
        let costs: Vec<u32> = Preset::ALL
            .iter()
            .map(|p| {
                let q = p.quality();
                q.samples + q.hbao.directions * q.hbao.steps + q.gtao.directions * q.gtao.steps
            })
            .collect();
        assert!(costs.windows(2).all(|w| w[0] < w[1]), "{costs:?}");
        assert_eq!(Preset::Medium.quality().samples, 16);
        assert_eq!(Preset::Medium.quality().hbao, HorizonSteps::new(4, 8));
        let mut q = Quality::uniform(3, HorizonSteps::new(2, 5));
        assert_eq!(
            (q.samples, q.hbao, q.gtao),
            (3, q.gtao, HorizonSteps::new(2, 5))
        );
        for steps in q.horizons_mut() {
            steps.steps = 7;
        }
        assert_eq!((q.hbao.steps, q.gtao.steps), (7, 7));
    }
}
