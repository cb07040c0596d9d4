//! The HTML pages of `vkao render` and `vkao bench` ([`super::html::Page`]), built from the
//! same typed reports their `report.json` and `bench.json` are written from: the settings
//! table is the report's own JSON, flattened; every figure is a field of the report.

use serde::Serialize;
use vkao::settings::method::Method;

use super::html::{BarChart, Cell, Comparison, LineChart, Page, Picture, Series, Table};
use super::metrics::ErrorReport;
use super::run::{ByMethod, RenderReport, RunHeader};
use crate::bench::path::PathBenchReport;
use crate::bench::tables::normals_name;
use crate::bench::BenchReport;
use crate::method::LabMethod;
use crate::timing::compare::Compared;

/// The PNG files' bytes a page inlines, by file name (`ao-gtao.png`); `None` for a file the
/// run did not write.
pub type Files<'a> = &'a dyn Fn(&str) -> Option<Vec<u8>>;

/// `(path, value)` rows of a JSON value's leaves, `prefix` first (`settings.hbao.steps`).
fn flatten(value: &serde_json::Value, prefix: &str, rows: &mut Vec<(String, String)>) {
    match value {
        serde_json::Value::Object(map) => {
            for (key, v) in map {
                let path = match prefix {
                    "" => key.clone(),
                    p => format!("{p}.{key}"),
                };
                flatten(v, &path, rows);
            }
        }
        serde_json::Value::Null => {}
        serde_json::Value::String(text) => rows.push((prefix.to_string(), text.clone())),
        leaf => rows.push((prefix.to_string(), leaf.to_string())),
    }
}

/// The settings rows of a report: the JSON of its fields `keys`, flattened.
fn settings_rows(report: &impl Serialize, keys: &[&str]) -> Vec<(String, String)> {
    let value = serde_json::to_value(report).unwrap_or_default();
    let mut rows = Vec::new();
    for key in keys {
        if let Some(v) = value.get(key) {
            flatten(v, key, &mut rows);
        }
    }
    rows
}

fn subtitle(header: &RunHeader) -> String {
    format!(
        "vkao {}{} on {} ({}), CPU {}",
        header.vkao_version,
        header
            .commit
            .map(|c| format!(" at {c}"))
            .unwrap_or_default(),
        header.device.name,
        header.device.driver,
        header.cpu.describe()
    )
}

/// One row of figures of a method's error, interior pixels first.
fn error_cells(name: &str, gpu_ms: Option<f64>, error: &ErrorReport) -> Vec<Cell> {
    let interior = &error.interior;
    vec![
        Cell::Text(name.to_string()),
        Cell::number(gpu_ms, 3),
        Cell::number(interior.rmse, 4),
        Cell::signed(interior.bias, 4),
        Cell::number(interior.mae, 4),
        Cell::number(interior.p99, 4),
        Cell::number(error.edge.rmse, 4),
        Cell::number(Some(interior.pixels as f64), 0),
    ]
}

const ERROR_HEADER: [&str; 8] = [
    "method",
    "GPU ms",
    "RMSE",
    "bias",
    "MAE",
    "p99",
    "edge RMSE",
    "pixels",
];

/// The comparisons of `methods` against the reference, from the files a run wrote.
fn comparisons(methods: impl Iterator<Item = LabMethod>, files: Files) -> Vec<Comparison> {
    let Some(reference) = files("ao-reference.png") else {
        return Vec::new();
    };
    methods
        .filter_map(|m| {
            let name = m.name();
            Some(Comparison {
                name: name.to_string(),
                method: files(&format!("ao-{name}.png"))?,
                reference: reference.clone(),
                error_map: files(&format!("error-{name}.png")),
            })
        })
        .collect()
}

/// The report fields of the view, first in every page's settings.
const VIEW_KEYS: [&str; 6] = [
    "scene",
    "camera",
    "projection",
    "resolution",
    "guard_band",
    "radius",
];

/// The page of a `vkao render` run.
pub fn render_page(report: &RenderReport, files: Files) -> Page {
    let mut page = Page {
        title: format!("vkao render: {}", report.view.scene.name),
        subtitle: subtitle(&report.header),
        settings: settings_rows(
            report,
            &[
                &VIEW_KEYS[..],
                &["preset", "settings", "frames", "reference", "path"],
            ]
            .concat(),
        ),
        ..Page::default()
    };
    // The path's frames are charted, not listed.
    page.settings
        .retain(|(name, _)| !name.starts_with("path.frames"));
    // The GPU time of a screen-space method; the lab's own run on the CPU.
    let gpu_ms = |method: LabMethod| -> Option<f64> {
        let method = method.screen_space()?;
        let passes = report
            .passes
            .iter()
            .filter(|p| p.pass.method() == Some(method));
        Some(passes.map(|p| p.times.ms).sum())
    };
    if !report.errors.0.is_empty() {
        page.tables.push(Table {
            caption: "Error against the reference, over pixels at least one pixel from a \
                      depth discontinuity (edge RMSE: the others)"
                .into(),
            header: ERROR_HEADER.map(String::from).to_vec(),
            rows: report
                .errors
                .0
                .iter()
                .map(|(m, e)| error_cells(m.name(), gpu_ms(*m), e))
                .collect(),
            folded: false,
        });
    }
    page.bars.push(BarChart {
        title: format!(
            "GPU time of each pass (median of {} frame{})",
            report.frames,
            if report.frames == 1 { "" } else { "s" }
        ),
        unit: "ms".into(),
        bars: report
            .passes
            .iter()
            .map(|p| (p.pass.to_string(), p.times.ms))
            .collect(),
    });
    if let Some(path) = &report.path {
        let series = |of: &dyn Fn(&ByMethod<ErrorReport>, LabMethod) -> Option<f64>| {
            let methods: Vec<LabMethod> = path
                .frames
                .first()
                .map(|f| f.errors.0.iter().map(|(m, _)| *m).collect())
                .unwrap_or_default();
            methods
                .into_iter()
                .map(|m| Series {
                    name: m.name().into(),
                    rgb: m.spec().plot_rgb,
                    points: path
                        .frames
                        .iter()
                        .filter_map(|f| Some((f64::from(f.index), of(&f.errors, m)?)))
                        .collect(),
                })
                .collect::<Vec<_>>()
        };
        let rmse = |errors: &ByMethod<ErrorReport>, m: LabMethod| {
            let found = errors.0.iter().find(|(e, _)| *e == m);
            found.and_then(|(_, e)| e.interior.rmse)
        };
        let errors = series(&rmse);
        if errors.iter().any(|s| !s.points.is_empty()) {
            page.lines.push(LineChart {
                title: format!("Error along the path {}", path.path),
                x_label: "frame".into(),
                y_label: "RMSE".into(),
                series: errors,
            });
        }
        page.lines.push(LineChart {
            title: "GPU time of each frame".into(),
            x_label: "frame".into(),
            y_label: "ms".into(),
            series: vec![Series {
                name: "all passes".into(),
                rgb: [90, 90, 90],
                points: path
                    .frames
                    .iter()
                    .map(|f| (f64::from(f.index), f.gpu_ms))
                    .collect(),
            }],
        });
    }
    page.comparisons = comparisons(report.errors.0.iter().map(|(m, _)| *m), files);
    page
}

/// The page of a `vkao bench` run: its table of every configuration, the baseline's marks
/// when there was one, its Pareto plot and comparison strip, and each method at its default
/// preset against the reference.
pub fn bench_page(report: &BenchReport, files: Files, baseline: Option<&Vec<Compared>>) -> Page {
    let mut page = Page {
        title: format!("vkao bench: {}", report.view.scene.name),
        subtitle: subtitle(&report.header),
        settings: settings_rows(
            report,
            &[
                &VIEW_KEYS[..],
                &["warmup", "frames", "base_settings", "reference"],
            ]
            .concat(),
        ),
        ..Page::default()
    };
    let mut header = vec!["configuration".to_string()];
    header.extend(ERROR_HEADER[1..].iter().map(|h| h.to_string()));
    page.tables.push(Table {
        caption: "Every configuration: its AO time (kernel and denoise, median) and its error \
                  against the reference"
            .into(),
        header,
        rows: report
            .rows
            .iter()
            .map(|row| {
                let config = &row.config;
                let name = format!(
                    "{} {} ({}, {}, {})",
                    config.method.name(),
                    config.label,
                    config.resolution.name(),
                    config.blur_name(),
                    normals_name(config.normals)
                );
                error_cells(&name, Some(row.ao_ms), &row.error)
            })
            .collect(),
        folded: true,
    });
    if let Some(rows) = baseline {
        page.tables.push(Table {
            caption: "Against the baseline: AO time, median and 5th-95th percentiles (a row is \
                      marked only where the ranges do not overlap)"
                .into(),
            header: [
                "configuration",
                "baseline ms",
                "ms",
                "ratio",
                "p5",
                "p95",
                "mark",
            ]
            .map(String::from)
            .to_vec(),
            rows: rows
                .iter()
                .map(|r| {
                    vec![
                        Cell::Text(r.name.clone()),
                        Cell::number(Some(r.old.median), 3),
                        Cell::number(Some(r.new.median), 3),
                        Cell::number(Some(r.ratio), 3),
                        Cell::number(Some(r.new.p5), 3),
                        Cell::number(Some(r.new.p95), 3),
                        Cell::Text(format!("{:?}", r.mark).to_lowercase()),
                    ]
                })
                .collect(),
            folded: false,
        });
    }
    for (file, caption) in [
        ("pareto.png", "Error against GPU time"),
        ("compare.png", "Every method at its default preset"),
    ] {
        if let Some(png) = files(file) {
            page.pictures.push(Picture {
                caption: caption.into(),
                png,
            });
        }
    }
    page.comparisons = comparisons(Method::ALL.map(LabMethod::from).into_iter(), files);
    page
}

/// The page of a `vkao bench --path` run: each configuration's settled error and time,
/// the error of every frame and the settled error against time.
pub fn path_bench_page(report: &PathBenchReport, files: Files) -> Page {
    let mut page = Page {
        title: format!(
            "vkao bench along {}: {}",
            report.path, report.view.scene.name
        ),
        subtitle: subtitle(&report.header),
        settings: settings_rows(
            report,
            &[
                &VIEW_KEYS[..],
                &["path", "temporal_frames", "base_settings", "reference"],
            ]
            .concat(),
        ),
        ..Page::default()
    };
    page.tables.push(Table {
        caption: "Every configuration: the interior RMSE over the last half of the frames, \
                  the error on the pixels the path disoccludes, and the GPU time"
            .into(),
        header: [
            "configuration",
            "settled RMSE",
            "disoccluded RMSE",
            "AO ms",
            "frame ms",
        ]
        .map(String::from)
        .to_vec(),
        rows: report
            .rows
            .iter()
            .map(|row| {
                let config = &row.config;
                vec![
                    Cell::Text(format!(
                        "{} {}, accumulating {}",
                        config.method.name(),
                        config.preset.name(),
                        config.temporal_frames
                    )),
                    Cell::number(row.settled_rmse, 4),
                    Cell::number(row.disoccluded.rmse, 4),
                    Cell::number(Some(row.ao_ms), 3),
                    Cell::number(Some(row.frame_ms), 3),
                ]
            })
            .collect(),
        folded: false,
    });
    for (file, caption) in [
        ("errors.png", "Error of every frame along the path"),
        ("pareto.png", "Settled error against GPU time"),
    ] {
        if let Some(png) = files(file) {
            page.pictures.push(Picture {
                caption: caption.into(),
                png,
            });
        }
    }
    page
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_are_the_reports_json_flattened() {
        let value = serde_json::json!({
            "radius": 0.5,
            "settings": {"hbao": {"steps": 8}, "blur_radius": 4, "thickness": null},
            "scene": {"name": "a <b>"},
            "other": 1,
        });
        let rows = settings_rows(&value, &["scene", "radius", "settings"]);
        assert_eq!(
            rows,
            [
                ("scene.name".to_string(), "a <b>".to_string()),
                ("radius".to_string(), "0.5".to_string()),
                ("settings.hbao.steps".to_string(), "8".to_string()),
                ("settings.blur_radius".to_string(), "4".to_string()),
            ]
        );
    }
}
