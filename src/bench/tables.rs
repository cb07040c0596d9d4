//! The bench's table as Markdown (sorted by time) and CSV (every figure).

use std::fmt::Write as _;

use crate::bench::{BenchRow, SkipSaving};
use crate::normals::NormalSource;

/// The normal source as the CLI names it.
fn normals_name(normals: NormalSource) -> &'static str {
    match normals {
        NormalSource::Depth => "depth",
        NormalSource::Given => "geometric",
    }
}

fn psnr(v: Option<f64>) -> String {
    v.map_or("inf".to_string(), |p| format!("{p:.2}"))
}

/// A Markdown table, fastest first, with the interior error figures.
pub fn markdown(rows: &[BenchRow], title: &str) -> String {
    let mut sorted: Vec<&BenchRow> = rows.iter().collect();
    sorted.sort_by(|a, b| a.ao_ms.total_cmp(&b.ao_ms));
    let mut out = format!("# {title}\n\n");
    out.push_str("Errors against the ray-traced reference over pixels at least one pixel from a depth discontinuity; times are GPU medians (kernel and blur; whole frame).\n\n");
    out.push_str(
        "| method | setting | blur | normals | AO ms | frame ms | RMSE | bias | p99 | PSNR dB |\n",
    );
    out.push_str("|---|---|---|---|---|---|---|---|---|---|\n");
    for r in sorted {
        let e = &r.error.interior;
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {:.3} | {:.3} | {:.4} | {:+.4} | {:.4} | {} |",
            r.config.method.name(),
            r.config.label,
            if r.config.blur { "on" } else { "off" },
            normals_name(r.config.normals),
            r.ao_ms,
            r.frame_ms,
            e.rmse,
            e.bias,
            e.p99,
            psnr(e.psnr)
        );
    }
    out
}

/// Every figure of every row, one row per configuration.
pub fn csv(rows: &[BenchRow]) -> String {
    let mut out = String::from(
        "method,setting,samples,directions,steps,blur,normals,ao_ms,ao_min_ms,ao_max_ms,frame_ms,\
         rmse,mae,bias,p99,psnr,pixels,rmse_all,mae_all,bias_all,p99_all,psnr_all,pixels_all\n",
    );
    for r in rows {
        let (i, a) = (&r.error.interior, &r.error.all);
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.config.method.name(),
            r.config.label,
            r.config.samples,
            r.config.steps.directions,
            r.config.steps.steps,
            r.config.blur,
            normals_name(r.config.normals),
            r.ao_ms,
            r.ao_min_ms,
            r.ao_max_ms,
            r.frame_ms,
            i.rmse,
            i.mae,
            i.bias,
            i.p99,
            psnr(i.psnr),
            i.pixels,
            a.rmse,
            a.mae,
            a.bias,
            a.p99,
            psnr(a.psnr),
            a.pixels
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
