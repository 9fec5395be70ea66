//! The plots' data: the last rows of the recorder's columns (the same as the headless `trajectory.csv`) in a
//! fixed-capacity ring, so a long session uses bounded memory; the window exports as CSV with that header.

use crate::simulation::{Recorder, Simulation};
use std::io::Write;

/// 10 s at 100 Hz.
pub const DEFAULT_CAPACITY_ROWS: usize = 1000;
/// Record a row every this many seconds of simulated time.
pub const RECORD_INTERVAL_S: f64 = 0.01;

#[derive(Debug, Clone)]
pub struct History {
    /// Holds the columns and their sources; its own row store stays empty.
    recorder: Recorder,
    width: usize,
    capacity: usize,
    /// `capacity × width` values once full; row `i` of the window is at `(start + i) % capacity`.
    values: Vec<f64>,
    start: usize,
    len: usize,
    row: Vec<f64>,
}

impl History {
    pub fn new(sim: &Simulation, capacity_rows: usize) -> History {
        let recorder = Recorder::new(sim);
        let width = recorder.columns.len();
        History {
            recorder,
            width,
            capacity: capacity_rows.max(1),
            values: Vec::with_capacity(capacity_rows.max(1) * width),
            start: 0,
            len: 0,
            row: Vec::with_capacity(width),
        }
    }

    pub fn columns(&self) -> &[String] {
        &self.recorder.columns
    }

    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.recorder.columns.iter().position(|c| c == name)
    }

    /// Where a typed column is ([`crate::simulation::Recorder::index_of`]).
    pub fn index_of(&self, column: crate::simulation::Column) -> Result<usize, crate::simulation::MissingColumn> {
        self.recorder.index_of(column)
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn capacity(&self) -> usize {
        self.capacity
    }

    pub fn clear(&mut self) {
        self.values.clear();
        self.start = 0;
        self.len = 0;
    }

    /// Append the simulation's current row (after `control`, before `integrate`), dropping the oldest when full.
    pub fn push(&mut self, sim: &Simulation) {
        self.row.clear();
        self.recorder.row_into(sim, &mut self.row);
        if self.len < self.capacity {
            self.values.extend_from_slice(&self.row);
            self.len += 1;
        } else {
            let at = self.start * self.width;
            self.values[at..at + self.width].copy_from_slice(&self.row);
            self.start = (self.start + 1) % self.capacity;
        }
    }

    /// Row `i` of the window, oldest first.
    pub fn row(&self, i: usize) -> &[f64] {
        let r = (self.start + i) % self.capacity;
        &self.values[r * self.width..(r + 1) * self.width]
    }

    pub fn rows(&self) -> impl Iterator<Item = &[f64]> {
        (0..self.len).map(|i| self.row(i))
    }

    /// (t, value) of column `c` over the window.
    pub fn series(&self, c: usize) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.rows().map(move |r| (r[0], r[c]))
    }

    /// The newest value of column `name`.
    pub fn last(&self, name: &str) -> Option<f64> {
        let c = self.column_index(name)?;
        (self.len > 0).then(|| self.row(self.len - 1)[c])
    }

    /// The window as CSV, header and number format as [`Recorder::write_csv`].
    pub fn write_csv(&self, w: &mut impl Write) -> std::io::Result<()> {
        self.recorder.write_csv_rows(w, self.rows())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ring_keeps_the_newest_rows_and_exports_the_recorder_header() {
        let mut sim = Simulation::preset("fig3").expect("fig3");
        let mut history = History::new(&sim, 5);
        for _ in 0..12 {
            sim.control();
            history.push(&sim);
            sim.integrate();
        }
        assert_eq!(history.len(), 5);
        let times: Vec<f64> = history.rows().map(|r| r[0]).collect();
        for (k, t) in times.iter().enumerate() {
            assert!((t - (7 + k) as f64 * 1e-3).abs() < 1e-12, "{times:?}");
        }
        let mut csv = Vec::new();
        history.write_csv(&mut csv).expect("in memory");
        let text = String::from_utf8(csv).expect("utf-8");
        let header = text.lines().next().expect("a header");
        assert_eq!(header, Recorder::new(&sim).columns.join(","));
        assert_eq!(text.lines().count(), 6);
    }
}
