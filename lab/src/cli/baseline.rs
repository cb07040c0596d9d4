//! `--baseline OLD.json` and `--fail-above RATIO` of `vkao timing` and `vkao bench`: the
//! earlier run is read and checked before any work, and compared after the run's own files
//! are written.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{anyhow, bail, Result};
use vkao::figures::{compact, fixed};
use vkao_lab::timing::compare::RunTimes;
use vkao_lab::timing::compare::{
    compare, machine_warnings, over_limit, read_run, read_run_bytes, table, Compared, Kind, Mark,
};

/// The largest baseline file read, in bytes: a bench.json of the full sweep is about 180 KB
/// and a timing.json of every size a few hundred KB, so this leaves a hundredfold room.
const MAX_BASELINE_BYTES: u64 = 32 << 20;

/// An earlier run to compare with.
pub struct Baseline {
    path: PathBuf,
    kind: Kind,
    run: RunTimes,
    fail_above: Option<f64>,
}

/// The baseline of `--baseline` (none without it), read and checked, with `--fail-above`.
pub fn load(path: Option<&Path>, fail_above: Option<f64>, kind: Kind) -> Result<Option<Baseline>> {
    if let Some(ratio) = fail_above {
        if !(ratio.is_finite() && ratio > 0.0) {
            bail!(
                "--fail-above must be a positive ratio, got {}",
                compact(ratio)
            );
        }
    }
    let Some(path) = path else {
        return Ok(None);
    };
    let fail = |message: String| anyhow!("cannot read baseline {}: {message}", path.display());
    let bytes =
        vkao_lab::input::read_regular(path, MAX_BASELINE_BYTES).map_err(|e| fail(e.to_string()))?;
    let run = read_run_bytes(&bytes, kind).map_err(fail)?;
    Ok(Some(Baseline {
        path: path.to_path_buf(),
        kind,
        run,
        fail_above,
    }))
}

impl Baseline {
    /// The rows both `document` (the new run's JSON) and the baseline have, compared.
    pub fn compared(&self, document: &serde_json::Value) -> Result<Vec<Compared>> {
        let new = read_run(document, self.kind).map_err(|e| anyhow!("{e}"))?;
        Ok(compare(&new.rows, &self.run.rows))
    }

    /// Prints the comparison of `document` (the new run's JSON) with the baseline; exit
    /// status 1 when `--fail-above` is given and a row marked slower exceeds it.
    pub fn report(&self, document: &impl serde::Serialize) -> Result<ExitCode> {
        let document = serde_json::to_value(document)?;
        let new = read_run(&document, self.kind).map_err(|e| anyhow!("{e}"))?;
        for warning in machine_warnings(&new, &self.run) {
            warn!("{warning}");
        }
        let rows = self.compared(&document)?;
        say!(
            "\nagainst the baseline {} (commit {}): {} of {} rows in both",
            self.path.display(),
            // The baseline's own string: escaped, so it cannot start a line.
            self.run
                .commit
                .as_deref()
                .map_or("unknown".to_string(), |c| c.escape_debug().to_string()),
            rows.len(),
            new.rows.len()
        );
        for line in table(&rows) {
            say!("{line}");
        }
        if rows.is_empty() {
            // A gate that compares nothing passes nothing.
            let why = format!(
                "the baseline {} shares no row with this run: nothing was compared",
                self.path.display()
            );
            return match self.fail_above {
                Some(_) => {
                    warn!("error: {why}");
                    Ok(ExitCode::from(1))
                }
                None => {
                    warn!("warning: {why}");
                    Ok(ExitCode::SUCCESS)
                }
            };
        }
        let count = |mark| rows.iter().filter(|r| r.mark == mark).count();
        say!(
            "{} slower, {} faster (marked only where the p5-p95 ranges do not overlap)",
            count(Mark::Slower),
            count(Mark::Faster)
        );
        let Some(limit) = self.fail_above else {
            return Ok(ExitCode::SUCCESS);
        };
        let failing = over_limit(&rows, limit);
        if failing.is_empty() {
            return Ok(ExitCode::SUCCESS);
        }
        let names: Vec<String> = failing
            .iter()
            .map(|r| format!("{} ({}x)", r.name, fixed(r.ratio, 2)))
            .collect();
        warn!(
            "slower than the baseline by more than {}x: {}",
            compact(limit),
            names.join(", ")
        );
        Ok(ExitCode::from(1))
    }
}
