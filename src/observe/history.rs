//! A per-iteration history: every [`Iteration`] a solver reports, kept in memory and written
//! as `iterations.csv` (`iter,objective,inf_pr,inf_du,mu,step,elapsed_s,restoration`).
//!
//! Columns mean what [`Iteration`] says for the solver that produced them: for Ipopt
//! `inf_pr`/`inf_du` are its scaled primal/dual infeasibilities and `mu` the barrier
//! parameter; for iLQR/DDP `inf_pr` is the largest dynamics gap, `inf_du` the expected
//! improvement and `mu` the regularisation.

use super::{Control, Iteration, Observe};

/// Column names of [`History::to_csv`] (in order).
pub const HISTORY_COLUMNS: [&str; 8] = [
    "iter",
    "objective",
    "inf_pr",
    "inf_du",
    "mu",
    "step",
    "elapsed_s",
    "restoration",
];

/// Records every iteration, then passes it on to `inner` (whose answer it returns).
pub struct History<'a> {
    inner: &'a mut dyn Observe,
    /// Iterations seen so far.
    pub rows: Vec<Iteration>,
}

impl<'a> History<'a> {
    /// Record in front of `inner`.
    pub fn new(inner: &'a mut dyn Observe) -> Self {
        Self {
            inner,
            rows: Vec::new(),
        }
    }

    /// The table as CSV (header line first; `restoration` as 0/1).
    pub fn to_csv(&self) -> String {
        rows_to_csv(&self.rows)
    }
}

impl Observe for History<'_> {
    fn observe(&mut self, it: &Iteration) -> Control {
        self.rows.push(*it);
        self.inner.observe(it)
    }
}

/// `rows` as CSV in [`HISTORY_COLUMNS`] order (shortest round-trip float formatting).
pub fn rows_to_csv(rows: &[Iteration]) -> String {
    let mut s = HISTORY_COLUMNS.join(",");
    s.push('\n');
    for r in rows {
        s.push_str(&format!(
            "{},{:?},{:?},{:?},{:?},{:?},{:?},{}\n",
            r.iter,
            r.objective,
            r.inf_pr,
            r.inf_du,
            r.mu,
            r.step,
            r.elapsed,
            u8::from(r.restoration)
        ));
    }
    s
}

/// Read a table written by [`rows_to_csv`] (columns found by name, so extra or reordered
/// columns are fine; a missing column reads as NaN).
pub fn parse_csv(text: &str) -> Result<Vec<Iteration>, String> {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<&str> = lines.next().ok_or("empty file")?.split(',').collect();
    let col = |name: &str| header.iter().position(|h| h.trim() == name);
    let idx: Vec<Option<usize>> = HISTORY_COLUMNS.iter().map(|c| col(c)).collect();
    let mut out = Vec::new();
    for (n, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        let get = |k: usize| -> Result<f64, String> {
            match idx[k] {
                None => Ok(f64::NAN),
                Some(c) => cells
                    .get(c)
                    .and_then(|v| v.trim().parse::<f64>().ok())
                    .ok_or_else(|| format!("row {}: bad '{}'", n + 2, HISTORY_COLUMNS[k])),
            }
        };
        out.push(Iteration {
            iter: get(0)? as usize,
            objective: get(1)?,
            inf_pr: get(2)?,
            inf_du: get(3)?,
            mu: get(4)?,
            step: get(5)?,
            elapsed: get(6)?,
            restoration: get(7).is_ok_and(|v| v == 1.0),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observe::Silent;

    #[test]
    fn records_forwards_and_round_trips() {
        let mut inner = Silent;
        let mut h = History::new(&mut inner);
        for k in 0..3 {
            let it = Iteration {
                iter: k,
                objective: 1.0 / (k as f64 + 3.0),
                inf_pr: 10f64.powi(-(k as i32)),
                restoration: k == 1,
                ..Iteration::default()
            };
            assert_eq!(h.observe(&it), Control::Continue);
        }
        let csv = h.to_csv();
        assert!(csv.starts_with("iter,objective,inf_pr,inf_du,mu,step,elapsed_s,"));
        let back = parse_csv(&csv).unwrap();
        assert_eq!(back.len(), 3);
        for (a, b) in back.iter().zip(&h.rows) {
            assert_eq!(
                (a.iter, a.objective, a.inf_pr),
                (b.iter, b.objective, b.inf_pr)
            );
            assert_eq!(a.restoration, b.restoration);
        }
    }

    #[test]
    fn a_stop_request_of_the_inner_observer_is_passed_on() {
        let mut inner = |_: &Iteration| Control::Stop;
        let mut h = History::new(&mut inner);
        assert_eq!(h.observe(&Iteration::default()), Control::Stop);
        assert_eq!(h.rows.len(), 1);
    }
}
