//! `set.json` and `set.md` of `vkao bench --set`: every configuration's error on every
//! scene with the set's mean and worst, the march beside gtao's limit at each slab, and
//! each method's error taken apart.

use serde::Serialize;

use super::set::{thickness_name, SceneMeasure, THICKNESSES};
use crate::report::run::RunHeader;

/// `set.json`.
#[derive(Debug, Clone, Serialize)]
pub struct SetReport {
    /// Version, commit, device and CPU.
    #[serde(flatten)]
    pub header: RunHeader,
    /// The set's name.
    pub set: String,
    /// Image size of every scene.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Frames discarded before timing each row (temporal rows settle longer).
    pub warmup: u32,
    /// Frames timed per row.
    pub frames: u32,
    /// The reference's rays per pixel (and the march's).
    pub spp: u32,
    /// The seeds of the two references (the first is the one errors are against).
    pub seeds: [u64; 2],
    /// Every scene's figures.
    pub scenes: Vec<SceneMeasure>,
    /// Every configuration over the set.
    pub summary: Vec<SummaryRow>,
}

/// One configuration over the set: the mean and the worst of its scenes.
#[derive(Debug, Clone, Serialize)]
pub struct SummaryRow {
    /// The configuration's key (a march: `marched T0.5`).
    pub key: String,
    /// Mean interior RMSE over the scenes.
    pub mean_rmse: f64,
    /// The worst scene's interior RMSE.
    pub max_rmse: f64,
    /// Mean interior bias over the scenes.
    pub mean_bias: f64,
    /// Mean GPU ms over the scenes (none for the march, on the CPU).
    pub mean_ms: Option<f64>,
}

/// One figure per scene of a row: (RMSE, bias, GPU ms).
type Figures = Vec<Option<(f64, f64, Option<f64>)>>;

/// Every row key in order, with its figures on each scene: the kernels' configurations, then
/// the march at each slab.
fn rows(scenes: &[SceneMeasure]) -> Vec<(String, Figures)> {
    let Some(first) = scenes.first() else {
        return Vec::new();
    };
    let mut rows: Vec<(String, Figures)> = first
        .rows
        .iter()
        .map(|r| {
            let key = r.config.key.clone();
            let figures = scenes
                .iter()
                .map(|s| {
                    let row = s.row(&key)?;
                    Some((row.interior.rmse?, row.interior.bias?, Some(row.ao_ms)))
                })
                .collect();
            (key, figures)
        })
        .collect();
    for thickness in THICKNESSES {
        let figures = scenes
            .iter()
            .map(|s| {
                let m = s.marched.iter().find(|m| m.thickness == thickness)?;
                Some((m.interior.rmse?, m.interior.bias?, None))
            })
            .collect();
        rows.push((format!("marched {}", thickness_name(thickness)), figures));
    }
    rows
}

/// The set's mean and worst of every row measured on every scene.
pub fn summary(scenes: &[SceneMeasure]) -> Vec<SummaryRow> {
    rows(scenes)
        .into_iter()
        .filter_map(|(key, figures)| {
            let figures: Vec<(f64, f64, Option<f64>)> =
                figures.into_iter().collect::<Option<_>>()?;
            let n = figures.len() as f64;
            let ms: Option<Vec<f64>> = figures.iter().map(|f| f.2).collect();
            Some(SummaryRow {
                key,
                mean_rmse: figures.iter().map(|f| f.0).sum::<f64>() / n,
                max_rmse: figures.iter().map(|f| f.0).fold(0.0, f64::max),
                mean_bias: figures.iter().map(|f| f.1).sum::<f64>() / n,
                mean_ms: ms.map(|ms| ms.iter().sum::<f64>() / n),
            })
        })
        .collect()
}

fn cell(value: Option<f64>, digits: usize) -> String {
    value.map_or("-".to_string(), |v| format!("{v:.digits$}"))
}

fn signed(value: Option<f64>) -> String {
    value.map_or("-".to_string(), |v| format!("{v:+.4}"))
}

/// `set.md`: the tables of a set's run.
pub fn markdown(report: &SetReport) -> String {
    let scenes = &report.scenes;
    let mut md = format!(
        "# vkao bench --set {}\n\n{} scenes at {} x {}, reference {} spp (seeds {} and {}), \
         on {}; interior pixels.\n\n",
        report.set,
        scenes.len(),
        report.width,
        report.height,
        report.spp,
        report.seeds[0],
        report.seeds[1],
        report.header.device.name
    );
    md += "## Scenes\n\n| scene | features | triangles | R | interior pixels | reference noise |\n|---|---|---|---|---|---|\n";
    for s in scenes {
        md += &format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            s.name,
            s.features.join(", "),
            s.triangles,
            s.radius,
            s.interior_pixels,
            cell(s.reference_noise, 4)
        );
    }
    let names: Vec<&str> = scenes.iter().map(|s| s.name.as_str()).collect();
    let header = |first: &str, last: &[&str]| {
        let columns = [&[first][..], &names, last].concat();
        format!(
            "| {} |\n|{}\n",
            columns.join(" | "),
            "---|".repeat(columns.len())
        )
    };
    let table = rows(scenes);
    let summary = &report.summary;
    let mean_of = |key: &str| summary.iter().find(|r| r.key == key);
    md += "\n## Interior RMSE\n\n";
    md += &header("configuration", &["mean", "worst", "mean ms"]);
    for (key, figures) in &table {
        let cells: Vec<String> = figures.iter().map(|f| cell(f.map(|f| f.0), 4)).collect();
        let s = mean_of(key);
        md += &format!(
            "| {key} | {} | {} | {} | {} |\n",
            cells.join(" | "),
            cell(s.map(|s| s.mean_rmse), 4),
            cell(s.map(|s| s.max_rmse), 4),
            cell(s.and_then(|s| s.mean_ms), 2)
        );
    }
    md += "\n## Interior bias (too bright is positive)\n\n";
    md += &header("configuration", &["mean"]);
    for (key, figures) in &table {
        let cells: Vec<String> = figures.iter().map(|f| signed(f.map(|f| f.1))).collect();
        md += &format!(
            "| {key} | {} | {} |\n",
            cells.join(" | "),
            signed(mean_of(key).map(|s| s.mean_bias))
        );
    }
    md += "\n## The error taken apart\n\n\
           total: the medium preset with the default denoise against the reference; model: the \
           limit count (32 x 32, or 1024 samples) without denoise against the reference, what \
           the method's model of the scene cannot capture; sampling: the medium preset without \
           denoise against the limit (RMSE, and the mean it moves); denoise shift: the denoised \
           image's mean less the raw one's (and, for hbao and gtao, less that of the medium \
           steps over 32 directions without denoise: the kernel's own output once its \
           directions converge); marched: the march's best constant slab, what another \
           estimator gets from the same depth buffer and the prepass's geometric normals; \
           gtao, geometric normals: gtao's limit from that same input, at its best constant \
           slab.\n\n\
           | scene | method | total | model (bias) | sampling (bias) | denoise shift (converged) | marched best | gtao best, geometric normals | reference noise |\n\
           |---|---|---|---|---|---|---|---|---|\n";
    let best_cell = |best: Option<(Option<f64>, f64)>| {
        best.map_or("-".into(), |(t, r)| {
            format!("{r:.4} ({})", thickness_name(t))
        })
    };
    for s in scenes {
        let (march, given) = (s.best_march(), s.best_gtao_given_normals());
        for d in &s.decomposition {
            md += &format!(
                "| {} | {} | {} | {} ({}) | {} ({}) | {} ({}) | {} | {} | {} |\n",
                s.name,
                d.method.name(),
                cell(d.total_rmse, 4),
                cell(d.model_rmse, 4),
                signed(d.model_bias),
                cell(d.sampling_rmse, 4),
                signed(d.sampling_bias),
                signed(d.denoise_shift),
                signed(d.denoise_shift_converged),
                best_cell(march),
                best_cell(given),
                cell(s.reference_noise, 4)
            );
        }
    }
    md
}
