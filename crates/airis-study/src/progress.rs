//! Progress that shows everywhere: on a terminal and in a log file (issue 41).
//!
//! Implementation details:
//! 1. One process-wide [`Mode`], set once by the command line ([`set_mode`]):
//!    [`Mode::Auto`] (the default) draws bars when standard error is a terminal and
//!    prints periodic lines otherwise (a log file, a Slurm job); [`Mode::Quiet`]
//!    prints nothing.
//! 2. Every long phase (training, a teacher's demonstrations, the planners, the
//!    evaluations) counts on a [`Phase`]: an indicatif bar with its elapsed time, ETA
//!    and latest message (the latest return) on a terminal, redrawn every second even
//!    while the count stands still; without a terminal, one line every
//!    [`Mode::Lines`] interval ([`DEFAULT_EVERY_S`], 30 s) with the same fields, from
//!    a reporter thread, and a closing line when the phase took longer than one
//!    interval. A phase shorter than an interval prints nothing (tests stay quiet).
//! 3. The lines go to standard error, as the bars do, so a study's standard output
//!    (its summaries) stays clean.

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Mutex;
use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, channel};
use std::time::Duration;

/// Seconds between progress lines without a terminal, by default.
pub const DEFAULT_EVERY_S: u64 = 30;

/// How progress shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mode {
    /// Bars on a terminal (standard error), else lines every [`DEFAULT_EVERY_S`] s.
    #[default]
    Auto,
    /// Bars (on standard error).
    Bars,
    /// One line per interval, whatever standard error is.
    Lines(Duration),
    /// Nothing.
    Quiet,
}

static MODE: Mutex<Mode> = Mutex::new(Mode::Auto);

/// Sets the process's progress mode (the command line's `--quiet` and
/// `--progress-every`).
pub fn set_mode(mode: Mode) {
    if let Ok(mut m) = MODE.lock() {
        *m = mode;
    }
}

/// Bars when standard error is a terminal, else lines every `every`.
pub fn auto(every: Duration) -> Mode {
    if std::io::stderr().is_terminal() { Mode::Bars } else { Mode::Lines(every) }
}

/// The mode in force, with [`Mode::Auto`] resolved against standard error.
pub fn mode() -> Mode {
    match MODE.lock().map(|m| *m).unwrap_or_default() {
        Mode::Auto => auto(Duration::from_secs(DEFAULT_EVERY_S)),
        m => m,
    }
}

/// A new group of bars for the mode in force (hidden unless [`Mode::Bars`]).
pub fn group() -> MultiProgress {
    let m = MultiProgress::new();
    if mode() != Mode::Bars {
        m.set_draw_target(ProgressDrawTarget::hidden());
    }
    m
}

/// One long phase's counter: `len` units of `unit` (episodes, flights), named `name`.
/// Dropping it (or [`Phase::finish`]) ends it.
pub struct Phase {
    bar: ProgressBar,
    reporter: Option<(Sender<()>, std::thread::JoinHandle<()>)>,
}

impl Phase {
    /// Starts a phase, its bar in `group` (see [`group`]) or alone.
    pub fn new(group: Option<&MultiProgress>, name: &str, len: u64, unit: &str) -> Self {
        let mode = mode();
        let bar = match (mode, group) {
            (Mode::Bars, Some(g)) => g.add(ProgressBar::new(len)),
            (Mode::Bars, None) => ProgressBar::new(len),
            _ => ProgressBar::hidden(),
        };
        bar.set_length(len);
        bar.set_style(
            ProgressStyle::with_template(&format!(
                "{{prefix:>10}} [{{bar:30}}] {{pos}}/{{len}} {unit}  {{elapsed_precise}} ETA {{eta_precise}}  {{msg}}"
            ))
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar.set_prefix(name.to_string());
        if mode == Mode::Bars {
            bar.enable_steady_tick(Duration::from_secs(1));
        }
        let reporter = match mode {
            Mode::Lines(every) => {
                let (tx, rx) = channel();
                let (b, name, unit) = (bar.clone(), name.to_string(), unit.to_string());
                Some((tx, std::thread::spawn(move || report(&rx, &b, &name, &unit, every))))
            }
            _ => None,
        };
        Self { bar, reporter }
    }

    /// A phase that shows nothing, whatever the mode (a caller's `--quiet`).
    pub fn hidden(len: u64) -> Self {
        let bar = ProgressBar::hidden();
        bar.set_length(len);
        Self { bar, reporter: None }
    }

    /// The phase's bar: `inc` it, `set_message` the latest return.
    pub fn bar(&self) -> &ProgressBar {
        &self.bar
    }

    /// Ends the phase (its closing line, if it printed any).
    pub fn finish(self) {}
}

impl Drop for Phase {
    fn drop(&mut self) {
        if let Some((tx, handle)) = self.reporter.take() {
            let _ = tx.send(());
            let _ = handle.join();
        }
        self.bar.finish_and_clear();
    }
}

/// The reporter thread of [`Mode::Lines`]: a line each `every` until told to stop,
/// then a closing line if it printed any.
fn report(stop: &Receiver<()>, bar: &ProgressBar, name: &str, unit: &str, every: Duration) {
    let mut printed = false;
    while let Err(RecvTimeoutError::Timeout) = stop.recv_timeout(every) {
        eprintln!("{}", line(bar, name, unit));
        printed = true;
    }
    if printed {
        eprintln!("{name}: done, {} {unit} in {}", bar.position(), hms(bar.elapsed()));
    }
}

/// One progress line: `name: pos/len unit (pct%), elapsed, ETA, message`.
pub fn line(bar: &ProgressBar, name: &str, unit: &str) -> String {
    let (pos, len) = (bar.position(), bar.length().unwrap_or(0));
    let pct = if len > 0 { 100.0 * pos as f64 / len as f64 } else { 0.0 };
    // The mean rate so far: indicatif's own estimate follows the recent rate, which a
    // phase without counted units (a teacher's demonstrations) drives to hours.
    let elapsed = bar.elapsed();
    let eta = if pos > 0 && pos < len { hms(elapsed.mul_f64((len - pos) as f64 / pos as f64)) } else { "-".into() };
    let msg = bar.message();
    let tail = if msg.is_empty() { String::new() } else { format!(", {msg}") };
    format!("{name}: {pos}/{len} {unit} ({pct:.0}%), {} elapsed, ETA {eta}{tail}", hms(elapsed))
}

/// `h:mm:ss`.
fn hms(d: Duration) -> String {
    let s = d.as_secs();
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_gives_the_count_the_times_and_the_message() {
        let bar = ProgressBar::hidden();
        bar.set_length(40);
        bar.inc(10);
        bar.set_message("last return 12.50");
        let l = line(&bar, "study", "episodes");
        assert!(l.starts_with("study: 10/40 episodes (25%), 0:00:00 elapsed, ETA "), "{l}");
        assert!(l.ends_with(", last return 12.50"), "{l}");
        assert_eq!(hms(Duration::from_secs(3723)), "1:02:03");
    }

    #[test]
    fn lines_mode_prints_from_a_reporter_and_stops_when_the_phase_ends() {
        set_mode(Mode::Lines(Duration::from_millis(20)));
        let p = Phase::new(None, "planners", 4, "flights");
        p.bar().inc(2);
        std::thread::sleep(Duration::from_millis(70));
        assert!(p.reporter.is_some());
        let t0 = std::time::Instant::now();
        drop(p);
        assert!(t0.elapsed() < Duration::from_millis(500), "the reporter stops at once");
        set_mode(Mode::Quiet);
        assert!(Phase::new(None, "x", 1, "u").reporter.is_none());
        set_mode(Mode::Auto);
    }
}
