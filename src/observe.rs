//! Progress and cancellation: the one observer every engine and study takes (STYLE.md: the
//! step knows nothing of jobs; whoever runs the loop reports and stops it). The job workers,
//! the CLI's progress bar and the tests each implement [`Observer`]; an engine reports the
//! fraction it has done and looks at [`Observer::is_cancelled`] at least every few hundred
//! milliseconds of work, returning its own "cancelled" error when asked to stop.

use std::sync::atomic::{AtomicUsize, Ordering};

/// Receives a computation's progress and tells it when to stop.
pub trait Observer: Sync {
    /// Fraction done in [0, 1] and a short message.
    fn report(&self, fraction: f64, message: &str);
    /// Whether the computation should stop (the job was dismissed, Ctrl-C was pressed).
    fn is_cancelled(&self) -> bool;
}

/// An observer that hears nothing and never cancels.
pub struct Silent;

impl Observer for Silent {
    fn report(&self, _fraction: f64, _message: &str) {}
    fn is_cancelled(&self) -> bool {
        false
    }
}

/// The computation stopped because its observer asked it to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("cancelled")]
pub struct Cancelled;

/// Returns `Err(Cancelled)` when `observer` asks to stop.
pub fn check(observer: &dyn Observer) -> Result<(), Cancelled> {
    if observer.is_cancelled() {
        Err(Cancelled)
    } else {
        Ok(())
    }
}

/// One stage of a larger computation: its fractions fill [start, start + span] of the parent's
/// and its messages are prefixed with a label.
pub struct Stage<'a> {
    parent: &'a dyn Observer,
    start: f64,
    span: f64,
    label: String,
}

impl<'a> Stage<'a> {
    /// The stage from `start` to `start + span` of `parent`, messages prefixed `label: ` (none
    /// when the label is empty).
    pub fn new(parent: &'a dyn Observer, start: f64, span: f64, label: impl Into<String>) -> Self {
        Self {
            parent,
            start,
            span,
            label: label.into(),
        }
    }
}

impl Observer for Stage<'_> {
    fn report(&self, fraction: f64, message: &str) {
        let f = self.start + self.span * fraction.clamp(0.0, 1.0);
        if self.label.is_empty() {
            self.parent.report(f, message);
        } else {
            self.parent.report(f, &format!("{}: {message}", self.label));
        }
    }
    fn is_cancelled(&self) -> bool {
        self.parent.is_cancelled()
    }
}

/// `total` equal parts of a computation that may run side by side (realisations, load cases):
/// the parent's fraction is `span` × (parts finished + the reporting part's own fraction) /
/// `total`.
pub struct Shares<'a> {
    parent: &'a dyn Observer,
    span: f64,
    total: usize,
    done: AtomicUsize,
}

impl<'a> Shares<'a> {
    /// `total` parts filling [0, span] of `parent`.
    pub fn new(parent: &'a dyn Observer, span: f64, total: usize) -> Self {
        Self {
            parent,
            span,
            total: total.max(1),
            done: AtomicUsize::new(0),
        }
    }

    /// The observer of one part, its messages prefixed `label: `.
    pub fn part(&self, label: impl Into<String>) -> Share<'_> {
        Share {
            shares: self,
            label: label.into(),
        }
    }

    /// Records one part as finished and reports `message(parts finished)`; returns how many
    /// are.
    pub fn finish(&self, message: impl FnOnce(usize) -> String) -> usize {
        let n = self.done.fetch_add(1, Ordering::SeqCst) + 1;
        self.parent
            .report(self.span * n as f64 / self.total as f64, &message(n));
        n
    }

    /// Parts finished so far.
    pub fn finished(&self) -> usize {
        self.done.load(Ordering::SeqCst)
    }

    /// The number of parts.
    pub fn total(&self) -> usize {
        self.total
    }

    /// The parent observer.
    pub fn parent(&self) -> &dyn Observer {
        self.parent
    }
}

/// The observer of one of [`Shares`]' parts.
pub struct Share<'a> {
    shares: &'a Shares<'a>,
    label: String,
}

impl Observer for Share<'_> {
    fn report(&self, fraction: f64, message: &str) {
        let s = self.shares;
        let done = s.done.load(Ordering::Relaxed) as f64;
        s.parent.report(
            s.span * (done + fraction.clamp(0.0, 1.0)) / s.total as f64,
            &format!("{}: {message}", self.label),
        );
    }
    fn is_cancelled(&self) -> bool {
        self.shares.parent.is_cancelled()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicBool;
    use std::sync::Mutex;

    #[derive(Default)]
    struct Recorder {
        seen: Mutex<Vec<(f64, String)>>,
        stop: AtomicBool,
    }

    impl Observer for Recorder {
        fn report(&self, fraction: f64, message: &str) {
            self.seen.lock().unwrap().push((fraction, message.into()));
        }
        fn is_cancelled(&self) -> bool {
            self.stop.load(Ordering::SeqCst)
        }
    }

    #[test]
    fn stages_and_shares_map_fractions_and_pass_cancellation_on() {
        let r = Recorder::default();
        Stage::new(&r, 0.2, 0.5, "solve").report(0.5, "half");
        Stage::new(&r, 0.0, 1.0, "").report(2.0, "clamped");
        let shares = Shares::new(&r, 0.9, 4);
        shares.part("case 1").report(0.5, "going");
        assert_eq!(shares.finish(|n| format!("{n} done")), 1);
        shares.part("case 2").report(0.5, "going");
        let seen = r.seen.lock().unwrap().clone();
        let fractions: Vec<f64> = seen.iter().map(|s| s.0).collect();
        let expected = [0.45, 1.0, 0.9 * 0.5 / 4.0, 0.9 / 4.0, 0.9 * 1.5 / 4.0];
        for (got, want) in fractions.iter().zip(expected) {
            assert!((got - want).abs() < 1e-15, "{fractions:?}");
        }
        assert_eq!(seen[0].1, "solve: half");
        assert_eq!(seen[1].1, "clamped");
        assert_eq!(seen[2].1, "case 1: going");
        assert!(check(&shares.part("x")).is_ok());
        r.stop.store(true, Ordering::SeqCst);
        assert_eq!(check(&shares.part("x")), Err(Cancelled));
        assert!(Stage::new(&r, 0.0, 1.0, "").is_cancelled());
        assert!(!Silent.is_cancelled());
    }
}
