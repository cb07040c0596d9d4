//! The bench's table as Markdown (sorted by time) and CSV (every figure).

use std::fmt::Write as _;

use crate::bench::{BenchRow, SkipSaving};
use crate::normals::NormalSource;
use crate::report::metrics::ErrorStats;

/// The normal source as the CLI names it.
fn normals_name(normals: NormalSource) -> &'static str {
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
            if r.config.blur { "on" } else { "off" },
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
        "method,setting,resolution,samples,directions,steps,blur,normals,ao_ms,ao_min_ms,ao_max_ms,frame_ms,\
         rmse,mae,bias,p99,psnr,pixels,rmse_all,mae_all,bias_all,p99_all,psnr_all,pixels_all,\
         rmse_edge,pixels_edge,fit_power,rmse_at_fit_power\n",
    );
    for r in rows {
        let (i, a) = (&r.error.interior, &r.error.all);
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.config.method.name(),
            r.config.label,
            r.config.resolution.name(),
            r.config.samples,
            r.config.steps.directions,
            r.config.steps.steps,
            r.config.blur,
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
