//! The power that brings an AO image closest to the reference: what a hand-tuned
//! [`vkao::settings::controls::Controls::power`] would do on that scene, reported beside the error so
//! that a user sees which part of an artist's power is correcting a method's bias.

use serde::Serialize;

use vkao::settings::controls::POWER_RANGE;

/// The best power and the error it leaves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PowerFit {
    /// The exponent p minimising the RMSE of k_A^p against the reference.
    pub power: f64,
    /// That RMSE.
    pub rmse: f64,
}

/// RMSE of `estimate^p` against `reference` over the pixels `mask` keeps.
fn rmse_at(p: f64, estimate: &[f32], reference: &[f32], mask: &[bool]) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for ((&k, &r), _) in estimate.iter().zip(reference).zip(mask).filter(|(_, &m)| m) {
        let e = f64::from(k).powf(p) - f64::from(r);
        sum += e * e;
        n += 1;
    }
    (sum / n as f64).sqrt()
}

/// The power within the controls' range that minimises the RMSE of `estimate^p` against
/// `reference` over the pixels `mask` keeps (the bench's interior pixels); `None` over no
/// pixels. A scan of 33 powers evenly spaced in log p, then golden-section search between
/// the best one's neighbours, to 1e-4 in log p.
pub fn fit_power(estimate: &[f32], reference: &[f32], mask: &[bool]) -> Option<PowerFit> {
    if !mask.iter().any(|&m| m) {
        return None;
    }
    let (low, high) = (POWER_RANGE.0.ln(), POWER_RANGE.1.ln());
    let error = |log_p: f64| rmse_at(log_p.exp(), estimate, reference, mask);
    let steps = 32;
    let at = |i: usize| low + (high - low) * i as f64 / steps as f64;
    let best = (0..=steps)
        .map(|i| (i, error(at(i))))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map_or(steps / 2, |(i, _)| i);
    let (mut a, mut b) = (at(best.saturating_sub(1)), at((best + 1).min(steps)));
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    while b - a > 1e-4 {
        let (c, d) = (b - ratio * (b - a), a + ratio * (b - a));
        if error(c) <= error(d) {
            b = d;
        } else {
            a = c;
        }
    }
    let log_p = 0.5 * (a + b);
    Some(PowerFit {
        power: log_p.exp(),
        rmse: error(log_p),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_known_power_is_found_and_its_error_is_zero() {
        let reference: Vec<f32> = (1..=50).map(|i| i as f32 / 50.0).collect();
        // The estimate is the reference to the power 1/2: p = 2 undoes it.
        let estimate: Vec<f32> = reference.iter().map(|r| r.sqrt()).collect();
        let mask = vec![true; reference.len()];
        let fit = fit_power(&estimate, &reference, &mask).unwrap();
        assert!((fit.power - 2.0).abs() < 1e-3, "{fit:?}");
        assert!(fit.rmse < 1e-4, "{fit:?}");
        // Already right: p = 1.
        let same = fit_power(&reference, &reference, &mask).unwrap();
        assert!((same.power - 1.0).abs() < 1e-3, "{same:?}");
        assert!(fit_power(&estimate, &reference, &[false; 50]).is_none());
    }
}
