//! A run's times against an earlier run's (`--baseline OLD.json` of `vkao timing` and
//! `vkao bench`): per row both runs have, the new median over the old, and a mark only where
//! the two 5th-95th percentile ranges do not overlap, so that noise within a run's own spread
//! never reads as a change.
//!
//! Rows are matched by name: `METHOD VARIANT WxH` in `timing.json` (the kernel's time),
//! `METHOD SETTING blur on|off normals SOURCE` in `bench.json`, with ` half` after it for
//! half-resolution rows (the method's passes, kernel and blur). A `bench.json` written before it had percentiles compares by its minimum and
//! maximum instead.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::cpu::Cpu;
use vkao::figures::{compact, fixed};

/// Which command wrote a JSON file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `vkao timing`'s `timing.json`.
    Timing,
    /// `vkao bench`'s `bench.json`.
    Bench,
}

impl Kind {
    fn file(self) -> &'static str {
        match self {
            Kind::Timing => "timing.json",
            Kind::Bench => "bench.json",
        }
    }
}

/// A row's time: its median and its 5th-95th percentile range, milliseconds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Range {
    /// Median.
    pub median: f64,
    /// 5th percentile.
    pub p5: f64,
    /// 95th percentile.
    pub p95: f64,
}

/// A named row of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct TimedRow {
    /// The row's name, the same in both runs.
    pub name: String,
    /// Its time.
    pub time: Range,
}

/// The times and device of one run, read from its JSON.
#[derive(Debug, Clone, PartialEq)]
pub struct RunTimes {
    /// The commit the run was built from, if it says.
    pub commit: Option<String>,
    /// The device's name and driver.
    pub device: (String, String),
    /// The CPU, where the file records it (files written before it did do not).
    pub cpu: Option<Cpu>,
    /// Every row with a time.
    pub rows: Vec<TimedRow>,
}

/// How a row's new time stands against its old one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Mark {
    /// The ranges overlap: no change that the runs' spread can show.
    Same,
    /// The whole new range is above the old one.
    Slower,
    /// The whole new range is below the old one.
    Faster,
}

/// One row both runs have.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Compared {
    /// The row's name.
    pub name: String,
    /// Its time in the new run.
    pub new: Range,
    /// Its time in the baseline.
    pub old: Range,
    /// New median over old median.
    pub ratio: f64,
    /// Slower, faster, or neither.
    pub mark: Mark,
}

/// The part of a `timing.json` or `bench.json` a comparison reads, parsed into types: every
/// other field is skipped as it is read, so that a large file costs little more than its
/// bytes (an untyped parse of a 140 MB array took gigabytes).
#[derive(Debug, Deserialize)]
struct RunDocument {
    commit: Option<String>,
    device: DeviceDocument,
    cpu: Option<Cpu>,
    #[serde(deserialize_with = "at_most_max_rows")]
    rows: Vec<RowDocument>,
}

/// The rows, refused as soon as there are more than [`MAX_ROWS`]: a file of millions of
/// `{}` rows would otherwise take gigabytes before any count was checked.
fn at_most_max_rows<'de, D: serde::Deserializer<'de>>(
    rows: D,
) -> Result<Vec<RowDocument>, D::Error> {
    struct Bounded;
    impl<'de> serde::de::Visitor<'de> for Bounded {
        type Value = Vec<RowDocument>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            write!(f, "an array of at most {MAX_ROWS} rows")
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(
            self,
            mut seq: A,
        ) -> Result<Self::Value, A::Error> {
            let mut rows = Vec::new();
            while let Some(row) = seq.next_element()? {
                if rows.len() == MAX_ROWS {
                    return Err(serde::de::Error::custom(format!(
                        "more than the {MAX_ROWS} rows a run can have"
                    )));
                }
                rows.push(row);
            }
            Ok(rows)
        }
    }
    rows.deserialize_seq(Bounded)
}

#[derive(Debug, Deserialize)]
struct DeviceDocument {
    name: String,
    driver: String,
}

/// A row of either file (the fields of the other kind absent).
#[derive(Debug, Deserialize)]
struct RowDocument {
    method: Option<String>,
    // timing.json
    variant: Option<String>,
    width: Option<u64>,
    height: Option<u64>,
    kernel_ms: Option<RangeDocument>,
    // bench.json
    label: Option<String>,
    blur: Option<bool>,
    denoise: Option<String>,
    normals: Option<String>,
    resolution: Option<String>,
    ao_ms: Option<f64>,
    ao_p5_ms: Option<f64>,
    ao_p95_ms: Option<f64>,
    ao_min_ms: Option<f64>,
    ao_max_ms: Option<f64>,
}

#[derive(Debug, Deserialize)]
struct RangeDocument {
    median: f64,
    p5: f64,
    p95: f64,
}

/// The most rows a run is read with (a bench has about 120, a timing run a few hundred).
pub const MAX_ROWS: usize = 100_000;

/// The rows of `document`, a JSON file of `kind`'s command, or why it is not one.
pub fn read_run(document: &Value, kind: Kind) -> Result<RunTimes, String> {
    let not = |e: String| format!("not a {} of vkao ({e})", kind.file());
    let parsed = RunDocument::deserialize(document).map_err(|e| not(e.to_string()))?;
    run_times(parsed, kind)
}

/// [`read_run`] of a file's bytes, parsed straight into types.
pub fn read_run_bytes(bytes: &[u8], kind: Kind) -> Result<RunTimes, String> {
    let parsed: RunDocument = serde_json::from_slice(bytes).map_err(|e| match e.classify() {
        serde_json::error::Category::Data => format!("not a {} of vkao ({e})", kind.file()),
        _ => format!("not JSON ({e})"),
    })?;
    run_times(parsed, kind)
}

/// A row's time, checked: finite and positive, the median within its range.
fn checked(row: usize, kind: Kind, range: Option<Range>) -> Result<Range, String> {
    let bad = |why: &str| format!("row {row} of the {}: {why}", kind.file());
    let range = range.ok_or_else(|| bad("it has no time"))?;
    let values = [range.p5, range.median, range.p95];
    if !values.iter().all(|v| v.is_finite() && *v > 0.0) {
        return Err(bad(&format!(
            "its times must be finite and positive milliseconds, got p5 {}, median {}, p95 {}",
            compact(range.p5),
            compact(range.median),
            compact(range.p95)
        )));
    }
    if !(range.p5 <= range.median && range.median <= range.p95) {
        return Err(bad("its median is outside its 5th-95th percentile range"));
    }
    Ok(range)
}

fn run_times(document: RunDocument, kind: Kind) -> Result<RunTimes, String> {
    let not = || format!("not a {} of vkao", kind.file());
    let mut timed = Vec::new();
    for (i, row) in document.rows.iter().enumerate() {
        let text = |v: &Option<String>| v.clone().ok_or_else(not);
        let (name, time) = match kind {
            Kind::Timing => {
                let name = format!(
                    "{} {} {}x{}",
                    text(&row.method)?,
                    text(&row.variant)?,
                    row.width.ok_or_else(not)?,
                    row.height.ok_or_else(not)?
                );
                let time = row.kernel_ms.as_ref().map(|k| Range {
                    median: k.median,
                    p5: k.p5,
                    p95: k.p95,
                });
                (name, time)
            }
            Kind::Bench => {
                // Half-resolution rows end in ` half`; full-resolution ones keep the names
                // of bench files written before the setting existed. The blur is `off` or
                // the denoise, `separable` in files from before there were two.
                let half = row.resolution.as_deref() == Some("half");
                let blur = match row.blur.ok_or_else(not)? {
                    true => row.denoise.clone().unwrap_or_else(|| "separable".into()),
                    false => "off".into(),
                };
                let name = format!(
                    "{} {} blur {} normals {}{}",
                    text(&row.method)?,
                    text(&row.label)?,
                    blur,
                    row.normals.as_deref().unwrap_or("depth"),
                    if half { " half" } else { "" }
                );
                // A bench.json written before it had percentiles: its minimum and maximum.
                let (low, high) = match row.ao_p5_ms {
                    Some(p5) => (Some(p5), row.ao_p95_ms),
                    None => (row.ao_min_ms, row.ao_max_ms),
                };
                let time = (|| {
                    Some(Range {
                        median: row.ao_ms?,
                        p5: low?,
                        p95: high?,
                    })
                })();
                (name, time)
            }
        };
        timed.push(TimedRow {
            name,
            time: checked(i + 1, kind, time)?,
        });
    }
    Ok(RunTimes {
        commit: document.commit,
        device: (document.device.name, document.device.driver),
        cpu: document.cpu,
        rows: timed,
    })
}

/// Every row of `new` that `old` has too, in `new`'s order.
pub fn compare(new: &[TimedRow], old: &[TimedRow]) -> Vec<Compared> {
    new.iter()
        .filter_map(|n| {
            let o = old.iter().find(|o| o.name == n.name)?;
            let (a, b) = (n.time, o.time);
            let mark = if a.p5 > b.p95 {
                Mark::Slower
            } else if a.p95 < b.p5 {
                Mark::Faster
            } else {
                Mark::Same
            };
            Some(Compared {
                name: n.name.clone(),
                new: a,
                old: b,
                ratio: a.median / b.median,
                mark,
            })
        })
        .collect()
}

/// The rows marked slower by more than `limit` (new median over old).
pub fn over_limit(rows: &[Compared], limit: f64) -> Vec<&Compared> {
    rows.iter()
        .filter(|r| r.mark == Mark::Slower && r.ratio > limit)
        .collect()
}

/// The warning lines for a baseline `old` taken on another machine than `new`: another
/// device or driver, another CPU, or a baseline that names no CPU (written before runs
/// recorded it). Times on different machines compare the machines as much as the code.
pub fn machine_warnings(new: &RunTimes, old: &RunTimes) -> Vec<String> {
    // The baseline's strings are a file's: escaped, so none can start a line of its own.
    let shown = |text: &str| text.escape_debug().to_string();
    let mut warnings = Vec::new();
    if new.device != old.device {
        warnings.push(format!(
            "warning: the baseline ran on {} ({}), this run on {} ({}): times on different \
             devices or drivers compare the devices as much as the code",
            shown(&old.device.0),
            shown(&old.device.1),
            shown(&new.device.0),
            shown(&new.device.1)
        ));
    }
    match (&new.cpu, &old.cpu) {
        (Some(new), Some(old)) if new != old => warnings.push(format!(
            "warning: the baseline ran on the CPU {}, this run on {}: under a software \
             Vulkan the times compare the CPUs as much as the code",
            shown(&old.describe()),
            shown(&new.describe())
        )),
        (Some(_), None) => warnings.push(
            "warning: the baseline names no CPU (it was written before vkao recorded one): \
             it may come from another machine, whose times would compare the CPUs as much \
             as the code"
                .to_string(),
        ),
        _ => {}
    }
    warnings
}

/// The comparison as text lines: a header, then a row per compared row.
pub fn table(rows: &[Compared]) -> Vec<String> {
    let width = rows.iter().map(|r| r.name.len()).max().unwrap_or(4).max(4);
    let mut lines = vec![format!(
        "{:<width$} {:>10} {:>10} {:>7} {:>19} {:>19}  {}",
        "row", "new ms", "old ms", "ratio", "new p5-p95", "old p5-p95", "mark"
    )];
    for r in rows {
        let range = |t: Range| format!("{}-{}", fixed(t.p5, 3), fixed(t.p95, 3));
        lines.push(format!(
            "{:<width$} {:>10} {:>10} {:>7} {:>19} {:>19}  {}",
            r.name,
            fixed(r.new.median, 3),
            fixed(r.old.median, 3),
            fixed(r.ratio, 2),
            range(r.new),
            range(r.old),
            match r.mark {
                Mark::Same => "",
                Mark::Slower => "slower",
                Mark::Faster => "faster",
            }
        ));
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn row(name: &str, p5: f64, median: f64, p95: f64) -> TimedRow {
        TimedRow {
            name: name.into(),
            time: Range { median, p5, p95 },
        }
    }

    #[test]
    fn only_ranges_apart_are_marked_and_only_marked_rows_fail() {
        let old = [
            row("a", 1.0, 1.1, 1.2),
            row("b", 1.0, 1.1, 1.2),
            row("c", 1.0, 1.1, 1.2),
            row("gone", 1.0, 1.0, 1.0),
        ];
        let new = [
            // Overlapping ranges: a median 1.5x higher is still no mark.
            row("a", 1.2, 1.65, 2.0),
            row("b", 2.0, 2.2, 2.4),
            row("c", 0.5, 0.55, 0.9),
            row("added", 1.0, 1.0, 1.0),
        ];
        let rows = compare(&new, &old);
        let marks: Vec<_> = rows.iter().map(|r| (r.name.as_str(), r.mark)).collect();
        assert_eq!(
            marks,
            [("a", Mark::Same), ("b", Mark::Slower), ("c", Mark::Faster)]
        );
        assert!((rows[1].ratio - 2.0).abs() < 1e-12);
        assert!(over_limit(&rows, 1.2).iter().map(|r| &r.name).eq(["b"]));
        assert!(over_limit(&rows, 2.5).is_empty());
        let lines = table(&rows);
        assert_eq!(lines.len(), 4);
        assert!(lines[2].ends_with("slower") && lines[3].ends_with("faster"));
    }

    #[test]
    fn runs_are_read_from_either_json_and_devices_compared() {
        let timing = json!({
            "commit": "abc", "device": { "name": "gpu", "driver": "1" },
            "rows": [{ "method": "gtao", "variant": "tile 8x8", "width": 64, "height": 36,
                       "kernel_ms": { "median": 2.0, "p5": 1.0, "p95": 3.0 } }]
        });
        let run = read_run(&timing, Kind::Timing).unwrap();
        assert_eq!(run.rows, [row("gtao tile 8x8 64x36", 1.0, 2.0, 3.0)]);
        assert_eq!(run.commit.as_deref(), Some("abc"));
        // An older bench.json without percentiles: its minimum and maximum.
        let bench = json!({
            "device": { "name": "gpu", "driver": "2" },
            "rows": [{ "method": "ssao", "label": "low", "blur": false, "normals": "depth",
                       "ao_ms": 2.0, "ao_min_ms": 1.5, "ao_max_ms": 2.5 }]
        });
        let run = read_run(&bench, Kind::Bench).unwrap();
        assert_eq!(
            run.rows,
            [row("ssao low blur off normals depth", 1.5, 2.0, 2.5)]
        );
        assert_eq!(
            read_run(&timing, Kind::Bench).unwrap_err(),
            "not a bench.json of vkao"
        );
        assert!(read_run_bytes(b"{}", Kind::Bench)
            .unwrap_err()
            .starts_with("not a bench.json of vkao (missing field"));
        assert!(read_run(&json!([1]), Kind::Timing).is_err());
        assert_eq!(run.cpu, None);
    }

    #[test]
    fn a_baseline_from_another_device_or_cpu_or_none_named_is_warned_of() {
        let cpu = |name: &str| {
            Cpu::from_cpuinfo(
                &format!("vendor_id: V\nmodel name: {name}\nflags: avx2\n"),
                2,
            )
        };
        let run = |driver: &str, cpu: Option<Cpu>| RunTimes {
            commit: None,
            device: ("llvmpipe".to_string(), driver.to_string()),
            cpu,
            rows: Vec::new(),
        };
        let this = run("1", Some(cpu("Xeon")));
        assert!(machine_warnings(&this, &this).is_empty());
        let warnings = machine_warnings(&this, &run("2", Some(cpu("EPYC"))));
        assert_eq!(warnings.len(), 2, "{warnings:?}");
        assert!(warnings[0]
            .starts_with("warning: the baseline ran on llvmpipe (2), this run on llvmpipe (1)"));
        assert!(
            warnings[1].starts_with(
                "warning: the baseline ran on the CPU EPYC (V family unknown model unknown; \
                 avx2; 2 threads), this run on Xeon ("
            ),
            "{warnings:?}"
        );
        // A baseline's string cannot start a line.
        let injected = machine_warnings(&this, &run("x\nerror: injected", Some(cpu("Xeon"))));
        assert_eq!(injected.len(), 1);
        assert!(!injected[0].contains('\n'), "{injected:?}");
        let old = machine_warnings(&this, &run("1", None));
        assert_eq!(old.len(), 1);
        assert!(
            old[0].starts_with("warning: the baseline names no CPU"),
            "{old:?}"
        );
        // A run that could not read its own CPU does not warn of the baseline's.
        assert!(machine_warnings(&run("1", None), &this).is_empty());
        // The CPU is read back as it was written.
        let timing = json!({
            "device": { "name": "llvmpipe", "driver": "1" }, "cpu": cpu("Xeon"),
            "rows": [{ "method": "gtao", "variant": "tile 8x8", "width": 64, "height": 36,
                       "kernel_ms": { "median": 2.0, "p5": 1.0, "p95": 3.0 } }]
        });
        assert_eq!(
            read_run(&timing, Kind::Timing).unwrap().cpu,
            Some(cpu("Xeon"))
        );
    }

    #[test]
    fn times_are_finite_positive_and_their_median_within_its_range() {
        let bench = |ms: f64, p5: f64, p95: f64| {
            json!({
                "device": { "name": "gpu", "driver": "1" },
                "rows": [{ "method": "ssao", "label": "low", "blur": false,
                           "ao_ms": ms, "ao_p5_ms": p5, "ao_p95_ms": p95 }]
            })
        };
        assert!(read_run(&bench(2.0, 1.0, 3.0), Kind::Bench).is_ok());
        for (ms, p5, p95) in [(0.0, 0.0, 1.0), (-12.0, -13.0, -11.0), (1e-9, -1.0, 1.0)] {
            let refused = read_run(&bench(ms, p5, p95), Kind::Bench).unwrap_err();
            assert!(
                refused
                    .starts_with("row 1 of the bench.json: its times must be finite and positive"),
                "{refused}"
            );
        }
        // JSON has no infinity: a literal beyond f64 is not a number it reads.
        let huge = br#"{"device": {"name": "g", "driver": "1"}, "rows": [{"method": "ssao",
            "label": "low", "blur": false, "ao_ms": 1e999, "ao_p5_ms": 1, "ao_p95_ms": 2}]}"#;
        assert!(read_run_bytes(huge, Kind::Bench).is_err());
        let outside = read_run(&bench(5.0, 1.0, 3.0), Kind::Bench).unwrap_err();
        assert!(
            outside.ends_with("outside its 5th-95th percentile range"),
            "{outside}"
        );
    }

    #[test]
    fn fields_a_comparison_does_not_read_are_skipped_unparsed() {
        // A large array nobody reads costs no tree of values.
        let filler = format!("[{}0]", "0,".repeat(200_000));
        let text = format!(
            r#"{{"passes": {filler}, "device": {{"name": "gpu", "driver": "1"}},
               "rows": [{{"method": "gtao", "variant": "tile 8x8", "width": 4, "height": 4,
               "kernel_ms": {{"median": 2.0, "p5": 1.0, "p95": 3.0}}, "extra": {filler}}}]}}"#
        );
        let run = read_run_bytes(text.as_bytes(), Kind::Timing).unwrap();
        assert_eq!(run.rows, [row("gtao tile 8x8 4x4", 1.0, 2.0, 3.0)]);
        let many = format!(
            r#"{{"device": {{"name": "g", "driver": "1"}}, "rows": [{}{{}}]}}"#,
            "{},".repeat(MAX_ROWS)
        );
        let refused = read_run_bytes(many.as_bytes(), Kind::Timing).unwrap_err();
        assert!(
            refused.contains("more than the 100000 rows a run can have"),
            "{refused}"
        );
    }
}
