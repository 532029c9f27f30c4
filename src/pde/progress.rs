//! The PDE solvers' view of the [`Observer`]: stages before the iteration, and each
//! iteration's residual turned into the fraction of the way, on a log scale, from the first
//! residual to the tolerance — never backwards (a restarted Krylov estimate or a settling
//! measure rises and falls; the bar does not). A multilevel solve gives each level its part of
//! the whole ([`Iterations::part`]).

use std::cell::Cell;

use crate::observe::Observer;

/// Progress of an iterative solve, reported to an observer.
pub struct Iterations<'a> {
    observer: &'a dyn Observer,
    tolerance: f64,
    /// This solve's share of the observer's [0, 1]: it starts at `start` and spans `span`.
    start: f64,
    span: f64,
    first: Cell<f64>,
    /// The furthest fraction of the iteration reported so far.
    furthest: Cell<f64>,
}

impl<'a> Iterations<'a> {
    /// Reports to `observer`; a residual of `tolerance` is the end of the iteration.
    pub fn new(observer: &'a dyn Observer, tolerance: f64) -> Self {
        Self {
            observer,
            tolerance,
            start: 0.0,
            span: 1.0,
            first: Cell::new(f64::NAN),
            furthest: Cell::new(0.0),
        }
    }

    /// The progress of one part of this solve (a level of a multilevel solve), filling
    /// [`start`, `start` + `span`] of this one's range, with its own first residual.
    pub fn part(&self, start: f64, span: f64) -> Iterations<'a> {
        Iterations {
            observer: self.observer,
            tolerance: self.tolerance,
            start: self.start + self.span * start.clamp(0.0, 1.0),
            span: self.span * span.clamp(0.0, 1.0),
            first: Cell::new(f64::NAN),
            furthest: Cell::new(0.0),
        }
    }

    /// A stage of the work before or after the iteration (fraction of this solve, 0–1).
    pub fn stage(&self, fraction: f64, message: &str) {
        self.report(fraction, message);
    }

    fn report(&self, fraction: f64, message: &str) {
        self.observer
            .report(self.start + self.span * fraction.clamp(0.0, 1.0), message);
    }

    /// After an operator application, with the current residual estimate: 10 % to 95 % of the
    /// whole as ln(r₀/r) / ln(r₀/tolerance).
    pub fn iteration(&self, iteration: usize, residual: f64) {
        self.iteration_towards(iteration, residual, self.tolerance);
    }

    /// [`Iterations::iteration`] for a solve that stops at `target` rather than at the
    /// tolerance (a multilevel level stops when its predicted remaining change is below a
    /// target of its own).
    pub fn iteration_towards(&self, iteration: usize, residual: f64, target: f64) {
        if self.first.get().is_nan() && residual.is_finite() && residual > 0.0 {
            self.first.set(residual);
        }
        let r0 = self.first.get();
        // Nothing to measure against until a first residual above the target; a residual of
        // exactly zero has converged.
        let fraction = if r0.is_nan() || r0 <= target {
            0.0
        } else if residual <= 0.0 {
            0.99
        } else {
            ((r0 / residual).ln() / (r0 / target).ln()).clamp(0.0, 0.99)
        };
        let fraction = fraction.max(self.furthest.get());
        self.furthest.set(fraction);
        self.report(
            0.1 + 0.85 * fraction,
            &format!("iteration {iteration}, residual {residual:.2e}"),
        );
    }

    /// A transient's step `step` of `last`: 10 % to 95 % of the whole in proportion.
    pub fn step(&self, step: usize, last: usize) {
        self.report(
            0.1 + 0.85 * step as f64 / last.max(1) as f64,
            &format!("step {step} of {last}"),
        );
    }

    /// Whether the observer asks to stop.
    pub fn cancelled(&self) -> bool {
        self.observer.is_cancelled()
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Mutex;

    use super::Iterations;
    use crate::observe::Observer;

    /// Records every fraction reported.
    #[derive(Default)]
    struct Record(Mutex<Vec<f64>>);

    impl Observer for Record {
        fn report(&self, fraction: f64, _message: &str) {
            self.0.lock().unwrap().push(fraction);
        }
        fn is_cancelled(&self) -> bool {
            false
        }
    }

    #[test]
    fn an_iteration_reports_the_log_way_to_the_tolerance_and_never_goes_back() {
        let record = Record::default();
        let it = Iterations::new(&record, 1e-6);
        it.iteration(1, 1.0); // the first residual: none of the way
        it.iteration(2, 1e-3); // half the way on a log scale
        it.iteration(3, 1e-1); // a restart's larger estimate: held at half
        it.iteration(4, 1e-9); // past the tolerance: held below the end
        let got = record.0.lock().unwrap().clone();
        let want = [0.1, 0.1 + 0.85 * 0.5, 0.1 + 0.85 * 0.5, 0.1 + 0.85 * 0.99];
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "{got:?}");
        }
        assert_eq!(got.len(), 4);
    }

    /// A first residual of zero (or none) is no start to measure from; a later zero residual
    /// has converged: the end, less the last stage.
    #[test]
    fn zero_residuals_neither_start_the_measure_nor_hold_it_back() {
        let record = Record::default();
        let it = Iterations::new(&record, 1e-6);
        it.iteration(1, 0.0);
        it.iteration(2, 1.0);
        it.iteration(3, 1e-3);
        it.iteration(4, 0.0);
        let got = record.0.lock().unwrap().clone();
        let want = [0.1, 0.1, 0.1 + 0.85 * 0.5, 0.1 + 0.85 * 0.99];
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "{got:?}");
        }
        // Already below the tolerance at the first residual: nothing to report but the start.
        let record = Record::default();
        let it = Iterations::new(&record, 1e-6);
        it.iteration(1, 1e-9);
        it.iteration(2, 1e-12);
        assert_eq!(*record.0.lock().unwrap(), vec![0.1, 0.1]);
        // Exactly at the tolerance: no way to go, so none gone.
        let record = Record::default();
        let it = Iterations::new(&record, 1e-6);
        it.iteration(1, 1e-6);
        it.iteration(2, 1e-7);
        assert_eq!(*record.0.lock().unwrap(), vec![0.1, 0.1]);
    }

    /// The observer's cancellation passes through, to every part.
    #[test]
    fn cancellation_is_the_observers() {
        struct Cancelled;
        impl Observer for Cancelled {
            fn report(&self, _: f64, _: &str) {}
            fn is_cancelled(&self) -> bool {
                true
            }
        }
        assert!(Iterations::new(&Cancelled, 1e-6).part(0.2, 0.5).cancelled());
        assert!(!Iterations::new(&Record::default(), 1e-6).cancelled());
    }

    /// A transient's steps fill 10 % to 95 % in proportion, inside the part they belong to.
    #[test]
    fn transient_steps_fill_their_share_in_proportion() {
        let record = Record::default();
        let whole = Iterations::new(&record, 1e-6);
        let part = whole.part(0.5, 0.5);
        part.step(0, 4);
        part.step(1, 4);
        part.step(4, 4);
        whole.step(3, 0);
        let got = record.0.lock().unwrap().clone();
        let want = [
            0.5 + 0.5 * 0.1,
            0.5 + 0.5 * (0.1 + 0.85 * 0.25),
            0.5 + 0.5 * 0.95,
            // No step count: the step over one, clamped to the whole.
            1.0,
        ];
        assert_eq!(got.len(), want.len());
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "{got:?}");
        }
    }

    #[test]
    fn a_part_fills_its_share_of_the_whole() {
        let record = Record::default();
        let whole = Iterations::new(&record, 1e-6);
        // The second of two levels, holding 80 % of the cells.
        let fine = whole.part(0.2, 0.8);
        fine.stage(0.0, "start");
        fine.stage(1.0, "end");
        fine.step(5, 10);
        let got = record.0.lock().unwrap().clone();
        let want = [0.2, 1.0, 0.2 + 0.8 * (0.1 + 0.85 * 0.5)];
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "{got:?}");
        }
        // A part of a part: a quarter of the fine level's second half.
        let inner = fine.part(0.5, 0.25);
        inner.stage(1.0, "end");
        let last = *record.0.lock().unwrap().last().unwrap();
        assert!((last - (0.2 + 0.8 * 0.75)).abs() < 1e-12);
    }
}
