//! The bench's table as Markdown (sorted by time) and CSV (every figure).

use std::fmt::Write as _;

use crate::bench::path::{AccumulationCost, PathRow};
use crate::bench::{BenchRow, SkipSaving};
use crate::report::metrics::{AngleStats, ErrorStats, BENT_NORMAL_MIN_K};
use vkao::settings::normals::NormalSource;

/// The normal source as the CLI names it.
pub fn normals_name(normals: NormalSource) -> &'static str {
    match normals {
        NormalSource::Depth => "depth",
        NormalSource::Given => "geometric",
    }
}

/// PSNR: `inf` for identical images, `-` where there were no pixels.
fn psnr(e: &ErrorStats) -> String {
    match (e.pixels, e.psnr) {
        (0, _) => "-".to_string(),
        (_, None) => "inf".to_string(),
        (_, Some(p)) => format!("{p:.2}"),
    }
}

/// A figure to 4 decimals (with its sign when `signed`), `-` where there were no pixels.
fn figure(v: Option<f64>, signed: bool) -> String {
    match v {
        Some(v) if signed => format!("{v:+.4}"),
        Some(v) => format!("{v:.4}"),
        None => "-".to_string(),
    }
}

/// A figure in full for the CSV, empty where there were no pixels.
fn field(v: Option<f64>) -> String {
    v.map_or(String::new(), |v| v.to_string())
}

/// A Markdown table, fastest first, with the interior error figures.
pub fn markdown(rows: &[BenchRow], title: &str) -> String {
    let mut sorted: Vec<&BenchRow> = rows.iter().collect();
    sorted.sort_by(|a, b| a.ao_ms.total_cmp(&b.ao_ms));
    let mut out = format!("# {title}\n\n");
    out.push_str("Errors against the ray-traced reference over pixels at least one pixel from a depth discontinuity (edge RMSE: over the pixels within one pixel of one); times are GPU medians (the method's passes; whole frame). Fit power: the power of k_A that would minimise the RMSE on this scene, and the RMSE it leaves.\n\n");
    out.push_str(
        "| method | setting | resolution | blur | normals | AO ms | frame ms | RMSE | bias | p99 | PSNR dB | edge RMSE | fit power | RMSE at it |\n",
    );
    out.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in sorted {
        let e = &r.error.interior;
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {:.3} | {:.3} | {} | {} | {} | {} | {} | {} | {} |",
            r.config.method.name(),
            r.config.label,
            r.config.resolution.name(),
            r.config.blur_name(),
            normals_name(r.config.normals),
            r.ao_ms,
            r.frame_ms,
            if e.pixels == 0 {
                "no pixels".to_string()
            } else {
                figure(e.rmse, false)
            },
            figure(e.bias, true),
            figure(e.p99, false),
            psnr(e),
            figure(r.error.edge.rmse, false),
            r.power_fit
                .map_or("-".to_string(), |f| format!("{:.3}", f.power)),
            figure(r.power_fit.map(|f| f.rmse), false),
        );
    }
    out
}

/// Every figure of every row, one row per configuration.
pub fn csv(rows: &[BenchRow]) -> String {
    let mut out = String::from(
        "method,setting,resolution,samples,directions,steps,blur,denoise,normals,ao_ms,ao_min_ms,ao_max_ms,frame_ms,\
         rmse,mae,bias,p99,psnr,pixels,rmse_all,mae_all,bias_all,p99_all,psnr_all,pixels_all,\
         rmse_edge,pixels_edge,fit_power,rmse_at_fit_power,bent_mean_degrees,bent_p90_degrees\n",
    );
    for r in rows {
        let (i, a) = (&r.error.interior, &r.error.all);
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.config.method.name(),
            r.config.label,
            r.config.resolution.name(),
            r.config.samples,
            r.config.steps.directions,
            r.config.steps.steps,
            r.config.blur,
            r.config.denoise.name(),
            normals_name(r.config.normals),
            r.ao_ms,
            r.ao_min_ms,
            r.ao_max_ms,
            r.frame_ms,
            field(i.rmse),
            field(i.mae),
            field(i.bias),
            field(i.p99),
            if i.pixels == 0 {
                String::new()
            } else {
                psnr(i)
            },
            i.pixels,
            field(a.rmse),
            field(a.mae),
            field(a.bias),
            field(a.p99),
            if a.pixels == 0 {
                String::new()
            } else {
                psnr(a)
            },
            a.pixels,
            field(r.error.edge.rmse),
            r.error.edge.pixels,
            field(r.power_fit.map(|f| f.power)),
            field(r.power_fit.map(|f| f.rmse)),
            field(r.bent_normals.and_then(|b| b.mean_degrees)),
            field(r.bent_normals.and_then(|b| b.p90_degrees)),
        );
    }
    out
}

/// The bent normals' errors as a Markdown section (empty without them): each row that has
/// them, fastest first, and the surface normal taken as the bent normal, the figure a bent
/// normal must beat.
pub fn bent_markdown(rows: &[BenchRow], baseline: Option<AngleStats>) -> String {
    let mut with: Vec<&BenchRow> = rows.iter().filter(|r| r.bent_normals.is_some()).collect();
    let Some(baseline) = baseline.filter(|_| !with.is_empty()) else {
        return String::new();
    };
    with.sort_by(|a, b| a.ao_ms.total_cmp(&b.ao_ms));
    let degrees = |v: Option<f64>| v.map_or("-".to_string(), |d| format!("{d:.2}"));
    let mut out = format!(
        "\n## Bent normals\n\nThe angle between each row's bent normals and the reference's, in degrees, over the interior pixels whose reference k_A is at least {} ({} pixels); the surface normal itself is {} degrees off on average (p90 {}).\n\n| method | setting | blur | normals | AO ms | mean deg | p90 deg |\n|---|---|---|---|---|---|---|\n",
        BENT_NORMAL_MIN_K,
        baseline.pixels,
        degrees(baseline.mean_degrees),
        degrees(baseline.p90_degrees)
    );
    for r in with {
        let b = r.bent_normals.unwrap_or(baseline);
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {:.3} | {} | {} |",
            r.config.method.name(),
            r.config.label,
            r.config.blur_name(),
            normals_name(r.config.normals),
            r.ao_ms,
            degrees(b.mean_degrees),
            degrees(b.p90_degrees)
        );
    }
    out
}

/// The skip comparison as a Markdown section.
pub fn skip_markdown(savings: &[SkipSaving]) -> String {
    let mut out = String::from("\n## Skipping background pixels\n\nEach kernel (blur off) with background pixels returning 1 at once and with them shaded at a stand-in depth, timed in alternating frames of one run.\n\n| method | background | skip ms | no-skip ms | saved |\n|---|---|---|---|---|\n");
    for s in savings {
        let saved = if s.no_skip_ms > 0.0 {
            1.0 - s.skip_ms / s.no_skip_ms
        } else {
            0.0
        };
        let _ = writeln!(
            out,
            "| {} | {:.0}% | {:.3} | {:.3} | {:.0}% |",
            s.method.name(),
            s.background_fraction * 100.0,
            s.skip_ms,
            s.no_skip_ms,
            saved * 100.0
        );
    }
    out
}

/// The path bench's table as Markdown: a row per configuration, by method, preset and
/// accumulation, with its settled and disoccluded error and its median times.
pub fn path_markdown(rows: &[PathRow], title: &str) -> String {
    let mut out = format!("# {title}\n\n");
    out.push_str("Settled: the mean interior RMSE over the last half of the frames, each against its own reference. Disoccluded: the RMSE over the pixels each frame saw for the first time (edges included), pooled over the frames. Times are GPU medians over the frames (the method's passes; whole frame).\n\n");
    out.push_str("| method | preset | accumulation | AO ms | frame ms | first frame RMSE | settled RMSE | disoccluded RMSE | disoccluded pixels |\n");
    out.push_str("|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        let accumulation = match r.config.temporal_frames {
            0 => "off".to_string(),
            n => n.to_string(),
        };
        let _ = writeln!(
            out,
            "| {} | {} | {} | {:.3} | {:.3} | {} | {} | {} | {} |",
            r.config.method.name(),
            r.config.preset.name(),
            accumulation,
            r.ao_ms,
            r.frame_ms,
            figure(r.frames.first().and_then(|f| f.rmse), false),
            figure(r.settled_rmse, false),
            figure(r.disoccluded.rmse, false),
            r.disoccluded.pixels
        );
    }
    out
}

/// Every frame of every path row: one line per configuration and frame.
pub fn path_csv(rows: &[PathRow]) -> String {
    let mut out = String::from("method,preset,temporal_frames,frame,rmse,ao_ms,disoccluded\n");
    for r in rows {
        for f in &r.frames {
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{}",
                r.config.method.name(),
                r.config.preset.name(),
                r.config.temporal_frames,
                f.index,
                field(f.rmse),
                f.ao_ms,
                f.disoccluded
            );
        }
    }
    out
}

/// The side-by-side cost of accumulation as a Markdown section.
pub fn accumulation_cost_markdown(costs: &[AccumulationCost]) -> String {
    let mut out = String::from("\n## What accumulation costs\n\nEach method at the medium preset with and without accumulation, rendered in alternating frames of one run along the path; GPU medians, ms. The accumulating pass is the accumulation's own, or with the one-pass denoise the denoise that also accumulates; the denoise columns are the passes that denoise without accumulating. What accumulation adds to the denoise is the accumulating pass and the denoise with it less the denoise without; the net is what turning accumulation on adds to the method's passes (gtao's kernel then samples half slices). Both as shares of the kernel without accumulation.\n\n| method | kernel with / without | accumulating pass | denoise with | denoise without | AO with | AO without | added to the denoise / kernel | net / kernel |\n|---|---|---|---|---|---|---|---|---|\n");
    for c in costs {
        let share = |ms: f64| {
            if c.kernel_alone_ms > 0.0 {
                format!("{:+.0}%", 100.0 * ms / c.kernel_alone_ms)
            } else {
                "-".to_string()
            }
        };
        // With the one-pass denoise no other pass denoises under accumulation.
        let blur = if c.blur_ms == 0.0 {
            "none".to_string()
        } else {
            format!("{:.3}", c.blur_ms)
        };
        let _ = writeln!(
            out,
            "| {} | {:.3} / {:.3} | {:.3} | {} | {:.3} | {:.3} | {:.3} | {} | {} |",
            c.method.name(),
            c.kernel_ms,
            c.kernel_alone_ms,
            c.temporal_ms,
            blur,
            c.blur_alone_ms,
            c.ao_ms,
            c.ao_alone_ms,
            share(c.temporal_ms + c.blur_ms - c.blur_alone_ms),
            share(c.ao_ms - c.ao_alone_ms)
        );
    }
    out
}
