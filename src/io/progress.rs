//! Progress of long computations, reported through a callback.
//!
//! A computation takes a [`Reporter`] (silent by default) and calls
//! [`Reporter::stage`] when it starts a stage of `total` units, [`Reporter::set`] as
//! it goes and [`Reporter::finish`] at the end. What is shown is the reporter's
//! business: [`Reporter::terminal`] draws an indicatif bar on a terminal and prints one
//! plain line every few seconds to stderr when there is none (CI logs, pipes);
//! [`Reporter::from_fn`] hands every update to a closure (bindings, GUIs, tests).

use std::fmt;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// One progress update: `done` of `total` units of `unit` in stage `stage`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProgressEvent<'a> {
    /// Stage name (for example the model name, or `round 2`).
    pub stage: &'a str,
    /// Units done so far.
    pub done: u64,
    /// Units in the stage.
    pub total: u64,
    /// What a unit is (`steps`, `candidates`, `per mille simulated`).
    pub unit: &'a str,
    /// The stage has ended.
    pub finished: bool,
}

/// A receiver of progress updates.
pub trait Progress: Send + Sync {
    /// Called at every update, with the stage's state.
    fn update(&self, event: ProgressEvent<'_>);
}

#[derive(Default)]
struct StageState {
    name: String,
    unit: String,
    total: u64,
    done: u64,
}

/// What a long computation reports to; cheap to clone, silent by default.
#[derive(Clone, Default)]
pub struct Reporter {
    sink: Option<Arc<dyn Progress>>,
    state: Arc<Mutex<StageState>>,
}

impl fmt::Debug for Reporter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(if self.sink.is_some() {
            "Reporter(active)"
        } else {
            "Reporter(silent)"
        })
    }
}

impl Reporter {
    /// Reports nothing.
    pub fn silent() -> Self {
        Self::default()
    }

    /// Reports to `sink`.
    pub fn new(sink: Arc<dyn Progress>) -> Self {
        Self {
            sink: Some(sink),
            state: Arc::default(),
        }
    }

    /// Hands every update to `f`.
    pub fn from_fn(f: impl Fn(ProgressEvent<'_>) + Send + Sync + 'static) -> Self {
        struct FnSink<F>(F);
        impl<F: Fn(ProgressEvent<'_>) + Send + Sync> Progress for FnSink<F> {
            fn update(&self, event: ProgressEvent<'_>) {
                (self.0)(event)
            }
        }
        Self::new(Arc::new(FnSink(f)))
    }

    /// A bar on a terminal (stderr), periodic one-line progress without one.
    pub fn terminal() -> Self {
        Self::new(Arc::new(Terminal::default()))
    }

    /// [`Reporter::terminal`] when `show`, else silent (the CLI's `--quiet`).
    pub fn terminal_if(show: bool) -> Self {
        if show {
            Self::terminal()
        } else {
            Self::silent()
        }
    }

    /// Whether anything receives the updates.
    pub fn is_active(&self) -> bool {
        self.sink.is_some()
    }

    fn emit(&self, finished: bool) {
        if let Some(sink) = &self.sink {
            let s = self.state.lock().unwrap_or_else(|p| p.into_inner());
            sink.update(ProgressEvent {
                stage: &s.name,
                done: s.done,
                total: s.total,
                unit: &s.unit,
                finished,
            });
        }
    }

    /// A stage of `total` units of `unit` starts.
    pub fn stage(&self, name: &str, total: u64, unit: &str) {
        if self.sink.is_none() {
            return;
        }
        {
            let mut s = self.state.lock().unwrap_or_else(|p| p.into_inner());
            *s = StageState {
                name: name.to_string(),
                unit: unit.to_string(),
                total,
                done: 0,
            };
        }
        self.emit(false);
    }

    /// `done` units of the current stage are complete.
    pub fn set(&self, done: u64) {
        if self.sink.is_none() {
            return;
        }
        self.state.lock().unwrap_or_else(|p| p.into_inner()).done = done;
        self.emit(false);
    }

    /// One more unit of the current stage is complete.
    pub fn inc(&self) {
        if self.sink.is_none() {
            return;
        }
        self.state.lock().unwrap_or_else(|p| p.into_inner()).done += 1;
        self.emit(false);
    }

    /// The current stage has ended.
    pub fn finish(&self) {
        self.emit(true);
    }
}

/// The terminal reporter: an indicatif bar when stderr is a terminal (a spinner with
/// the elapsed time for a stage of one unit), else a line `progress: <stage> ...` as
/// each stage starts and `progress: <stage> <done>/<total> <unit> (<pct> %, <elapsed>
/// s, ETA <s> s)` at most every 5 s.
#[derive(Default)]
struct Terminal {
    inner: Mutex<TerminalState>,
}

#[derive(Default)]
struct TerminalState {
    bar: Option<indicatif::ProgressBar>,
    stage: String,
    started: Option<Instant>,
    last_line: Option<Instant>,
}

impl Progress for Terminal {
    fn update(&self, e: ProgressEvent<'_>) {
        use std::io::IsTerminal;
        let mut st = self.inner.lock().unwrap_or_else(|p| p.into_inner());
        if st.stage != e.stage || st.started.is_none() {
            if let Some(b) = st.bar.take() {
                b.finish_and_clear();
            }
            st.stage = e.stage.to_string();
            st.started = Some(Instant::now());
            st.last_line = None;
            if std::io::stderr().is_terminal() {
                // a stage of one unit is work of unknown length: a spinner with its time
                let (b, template) = if e.total <= 1 {
                    let b = indicatif::ProgressBar::new_spinner();
                    b.enable_steady_tick(Duration::from_millis(120));
                    (b, "{spinner} {msg} ({elapsed})".to_string())
                } else {
                    (
                        indicatif::ProgressBar::new(e.total),
                        format!(
                            "{{msg}} [{{bar:40}}] {{human_pos}}/{{human_len}} {}, {{elapsed}}, ETA {{eta}}",
                            e.unit
                        ),
                    )
                };
                b.set_style(
                    indicatif::ProgressStyle::with_template(&template)
                        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
                );
                b.set_message(e.stage.to_string());
                st.bar = Some(b);
            } else if !e.finished {
                // a log gets one line as each stage starts, then periodic ones
                if e.total <= 1 {
                    eprintln!("progress: {} ...", e.stage);
                } else {
                    eprintln!("progress: {} ({} {}) ...", e.stage, e.total, e.unit);
                }
            }
        }
        if e.finished {
            if let Some(b) = st.bar.take() {
                b.finish_and_clear();
            } else if let Some(t0) = st.started {
                eprintln!(
                    "progress: {} done, {:.1} s",
                    e.stage,
                    t0.elapsed().as_secs_f64()
                );
            }
            st.started = None;
            return;
        }
        if let Some(b) = &st.bar {
            b.set_position(e.done);
            return;
        }
        let now = Instant::now();
        let due = st
            .last_line
            .is_none_or(|t| now.duration_since(t) >= Duration::from_secs(5));
        if due && e.done > 0 {
            st.last_line = Some(now);
            let elapsed = st
                .started
                .map(|t| now.duration_since(t).as_secs_f64())
                .unwrap_or(0.0);
            let pct = 100.0 * e.done as f64 / e.total.max(1) as f64;
            // remaining time at the mean rate so far
            let eta = elapsed * e.total.saturating_sub(e.done) as f64 / e.done as f64;
            eprintln!(
                "progress: {} {}/{} {} ({pct:.0} %, {elapsed:.1} s, ETA {eta:.0} s)",
                e.stage, e.done, e.total, e.unit
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_callback_sees_the_stage_its_units_and_the_end() {
        let seen = Arc::new(Mutex::new(Vec::new()));
        let s2 = seen.clone();
        let r = Reporter::from_fn(move |e| {
            s2.lock()
                .unwrap()
                .push((e.stage.to_string(), e.done, e.total, e.finished))
        });
        r.stage("run", 3, "steps");
        r.inc();
        r.set(3);
        r.finish();
        let seen = seen.lock().unwrap();
        assert_eq!(
            *seen,
            vec![
                ("run".to_string(), 0, 3, false),
                ("run".to_string(), 1, 3, false),
                ("run".to_string(), 3, 3, false),
                ("run".to_string(), 3, 3, true),
            ]
        );
        assert!(!Reporter::silent().is_active());
    }
}
