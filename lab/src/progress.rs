//! Progress of long work (the reference's rows, the bench's configurations, a camera path's
//! frames): a bar on stderr when it is a terminal; otherwise, as in a CI log or a pipe, one
//! line per step with the estimated time left, at most one a second (and always the last),
//! instead of nothing.

use std::io::{IsTerminal, Write};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// The least time between two lines when stderr is not a terminal.
const LINE_INTERVAL: Duration = Duration::from_secs(1);

/// A count of steps done out of a total, shown as it goes.
pub struct Progress {
    bar: indicatif::ProgressBar,
    /// Without a terminal: the lines' state.
    lines: Option<Mutex<Lines>>,
}

struct Lines {
    label: String,
    unit: String,
    total: u64,
    done: u64,
    message: String,
    started: Instant,
    last: Option<Instant>,
}

/// "about 12 s left" from `done` of `total` steps in `elapsed`.
pub fn time_left(done: u64, total: u64, elapsed: Duration) -> String {
    if done == 0 {
        return "time left unknown".into();
    }
    let left = elapsed.as_secs_f64() * (total.saturating_sub(done)) as f64 / done as f64;
    match left {
        s if s < 90.0 => format!("about {s:.0} s left"),
        s => format!("about {:.0} min left", s / 60.0),
    }
}

impl Progress {
    /// Progress through `total` steps of `unit` (`rows`, `configurations`), named `label`.
    pub fn new(label: &str, total: u64, unit: &str) -> Progress {
        Self::to(label, total, unit, std::io::stderr().is_terminal())
    }

    /// Progress that shows nothing.
    pub fn hidden() -> Progress {
        Progress {
            bar: indicatif::ProgressBar::hidden(),
            lines: None,
        }
    }

    fn to(label: &str, total: u64, unit: &str, terminal: bool) -> Progress {
        if terminal {
            let bar = indicatif::ProgressBar::new(total);
            let template = format!("{label} {{bar:40}} {{pos}}/{{len}} {unit} {{eta}} {{msg}}");
            bar.set_style(
                indicatif::ProgressStyle::with_template(&template)
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            return Progress { bar, lines: None };
        }
        let lines = Lines {
            label: label.into(),
            unit: unit.into(),
            total,
            done: 0,
            message: String::new(),
            started: Instant::now(),
            last: None,
        };
        Progress {
            bar: indicatif::ProgressBar::hidden(),
            lines: Some(Mutex::new(lines)),
        }
    }

    /// What the step now under way is (shown beside the count).
    pub fn set_message(&self, message: String) {
        if let Some(lines) = &self.lines {
            if let Ok(mut lines) = lines.lock() {
                lines.message = message;
            }
            return;
        }
        self.bar.set_message(message);
    }

    /// One more step done.
    pub fn inc(&self) {
        let Some(lines) = &self.lines else {
            self.bar.inc(1);
            return;
        };
        let Ok(mut lines) = lines.lock() else {
            return;
        };
        lines.done += 1;
        let now = Instant::now();
        let due = lines.last.is_none_or(|t| now - t >= LINE_INTERVAL);
        if due || lines.done == lines.total {
            lines.last = Some(now);
            let line = lines.line(now);
            // A failed write to stderr has nowhere left to be reported.
            let _ = writeln!(std::io::stderr().lock(), "{line}");
        }
    }

    /// The work is done: the bar goes.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

impl Lines {
    fn line(&self, now: Instant) -> String {
        let left = time_left(self.done, self.total, now - self.started);
        let message = match self.message.is_empty() {
            true => String::new(),
            false => format!(" ({})", self.message),
        };
        format!(
            "{}: {}/{} {}{message}, {left}",
            self.label, self.done, self.total, self.unit
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_time_left_scales_the_time_so_far() {
        assert_eq!(
            time_left(0, 10, Duration::from_secs(5)),
            "time left unknown"
        );
        assert_eq!(time_left(5, 10, Duration::from_secs(6)), "about 6 s left");
        assert_eq!(
            time_left(1, 11, Duration::from_secs(60)),
            "about 10 min left"
        );
        assert_eq!(time_left(10, 10, Duration::from_secs(60)), "about 0 s left");
    }

    #[test]
    fn a_piped_line_names_the_step_and_the_time_left() {
        let progress = Progress::to("bench", 4, "configurations", false);
        progress.set_message("gtao medium".into());
        let lines = progress.lines.as_ref().unwrap();
        let mut lines = lines.lock().unwrap();
        lines.done = 2;
        let start = lines.started;
        let line = lines.line(start + Duration::from_secs(10));
        assert_eq!(
            line,
            "bench: 2/4 configurations (gtao medium), about 10 s left"
        );
    }
}
