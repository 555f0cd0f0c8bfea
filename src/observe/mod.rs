//! Iteration observers: progress lines, logs, and stopping a solve from outside.
//!
//! Every iterative solver reports each iteration as an [`Iteration`] to an [`Observe`]r,
//! which may ask it to stop. A [`StopFlag`] shared with a Ctrl-C handler or a time budget
//! stops any running solve cleanly (the solver then returns its best iterate with status
//! `UserStop`).

mod history;

pub use history::{parse_csv as parse_history_csv, rows_to_csv, History, HISTORY_COLUMNS};

use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// One solver iteration as seen by an observer.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Iteration {
    /// Iteration number (0 = initial point).
    pub iter: usize,
    /// Objective value.
    pub objective: f64,
    /// Primal infeasibility (max constraint violation, solver's measure).
    pub inf_pr: f64,
    /// Dual infeasibility.
    pub inf_du: f64,
    /// Barrier parameter (interior point) or regularisation (DDP).
    pub mu: f64,
    /// Primal step length taken.
    pub step: f64,
    /// Seconds since the solve started.
    pub elapsed: f64,
    /// True while in a restoration phase.
    pub restoration: bool,
}

/// What an observer tells the solver after an iteration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    /// Keep going.
    Continue,
    /// Stop now and return the best iterate (status `UserStop`).
    Stop,
}

/// Receives every iteration of a solve.
pub trait Observe {
    /// Called once per iteration.
    fn observe(&mut self, it: &Iteration) -> Control;
}

/// Observes nothing.
#[derive(Default)]
pub struct Silent;

impl Observe for Silent {
    fn observe(&mut self, _it: &Iteration) -> Control {
        Control::Continue
    }
}

impl<F: FnMut(&Iteration) -> Control> Observe for F {
    fn observe(&mut self, it: &Iteration) -> Control {
        self(it)
    }
}

/// A shared stop request (Ctrl-C handlers, time budgets, other threads).
#[derive(Clone, Debug, Default)]
pub struct StopFlag(Arc<AtomicBool>);

impl StopFlag {
    /// A flag that is not raised.
    pub fn new() -> Self {
        Self::default()
    }
    /// Ask every solve watching this flag to stop.
    pub fn raise(&self) {
        self.0.store(true, Ordering::SeqCst);
    }
    /// Whether a stop was requested.
    pub fn is_raised(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}

/// Prints one line per iteration (`iter objective inf_pr inf_du time`) with a header every
/// 20 lines; readable in a terminal and in a log file.
pub struct ProgressLine<W: Write> {
    out: W,
    lines: usize,
    /// Optional stop flag checked after each iteration.
    pub stop: Option<StopFlag>,
    /// Optional wall-time budget in seconds.
    pub time_budget: Option<f64>,
    start: Instant,
}

impl<W: Write> ProgressLine<W> {
    /// Progress written to `out`.
    pub fn new(out: W) -> Self {
        Self {
            out,
            lines: 0,
            stop: None,
            time_budget: None,
            start: Instant::now(),
        }
    }
}

impl<W: Write> Observe for ProgressLine<W> {
    fn observe(&mut self, it: &Iteration) -> Control {
        if self.lines.is_multiple_of(20) {
            let _ = writeln!(
                self.out,
                "{:>5} {:>15} {:>10} {:>10} {:>9} {:>9}",
                "iter", "objective", "inf_pr", "inf_du", "step", "time[s]"
            );
        }
        self.lines += 1;
        let mark = if it.restoration { "r" } else { " " };
        let _ = writeln!(
            self.out,
            "{:>4}{mark} {:>15.8e} {:>10.3e} {:>10.3e} {:>9.2e} {:>9.2}",
            it.iter, it.objective, it.inf_pr, it.inf_du, it.step, it.elapsed
        );
        let _ = self.out.flush();
        let stopped = self.stop.as_ref().is_some_and(|s| s.is_raised());
        let over = self
            .time_budget
            .is_some_and(|b| self.start.elapsed().as_secs_f64() > b);
        if stopped || over {
            Control::Stop
        } else {
            Control::Continue
        }
    }
}
