//! Progress of a running campaign on stderr: an indicatif bar on a terminal, plain lines
//! otherwise (every ~5 % of the worlds or 10 s, and at the end).

use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

/// Interval between plain progress lines, at most.
const PLAIN_INTERVAL: Duration = Duration::from_secs(10);

/// Counters behind the plain lines.
struct Plain {
    done: u64,
    failed: u64,
    last_done: u64,
    last_time: Instant,
}

/// Reports finished worlds; thread-safe.
pub(crate) struct Progress {
    bar: Option<ProgressBar>,
    plain: Option<Mutex<Plain>>,
    total: u64,
    start: Instant,
}

impl Progress {
    /// A reporter for `total` worlds of which `already` are done; silent unless `enabled`.
    pub fn new(enabled: bool, total: u64, already: u64) -> Self {
        let start = Instant::now();
        let (bar, plain) = if !enabled {
            (None, None)
        } else if std::io::stderr().is_terminal() {
            let bar = ProgressBar::new(total);
            if let Ok(style) = ProgressStyle::with_template(
                "{bar:40.cyan/blue} {pos}/{len} worlds, {msg} [{elapsed_precise}, eta {eta}]",
            ) {
                bar.set_style(style);
            }
            bar.set_position(already);
            bar.set_message("0 failed");
            (Some(bar), None)
        } else {
            eprintln!("campaign: {total} worlds, {already} already done");
            let plain = Plain {
                done: already,
                failed: 0,
                last_done: already,
                last_time: start,
            };
            (None, Some(Mutex::new(plain)))
        };
        Self {
            bar,
            plain,
            total,
            start,
        }
    }

    /// One more world finished (`failed`: it failed).
    pub fn tick(&self, failed: bool, failures_so_far: u64) {
        if let Some(bar) = &self.bar {
            bar.inc(1);
            if failed {
                bar.set_message(format!("{failures_so_far} failed"));
            }
        }
        if let Some(plain) = &self.plain {
            let mut p = plain.lock().unwrap_or_else(|e| e.into_inner());
            p.done += 1;
            p.failed = failures_so_far;
            let step = (self.total / 20).max(1);
            let now = Instant::now();
            if p.done - p.last_done >= step || now - p.last_time >= PLAIN_INTERVAL {
                p.last_done = p.done;
                p.last_time = now;
                self.line(&p);
            }
        }
    }

    fn line(&self, p: &Plain) {
        let pct = if self.total > 0 {
            100.0 * p.done as f64 / self.total as f64
        } else {
            100.0
        };
        eprintln!(
            "campaign: {}/{} worlds ({pct:.0}%), {} failed in this run, {:.0} s",
            p.done,
            self.total,
            p.failed,
            self.start.elapsed().as_secs_f64()
        );
    }

    /// The campaign ended (or stopped on an error).
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish();
        }
        if let Some(plain) = &self.plain {
            let p = plain.lock().unwrap_or_else(|e| e.into_inner());
            if p.last_done != p.done || p.done == 0 {
                self.line(&p);
            }
        }
    }
}
