//! The CLI's observer (a module of the binary, not of the library): a progress bar on a
//! terminal — percentage, the engine's message, elapsed and remaining time — and Ctrl-C as
//! cancellation. Nothing is drawn when stderr is not a terminal or with `--quiet`; a first
//! Ctrl-C asks the solver to stop (it returns at its next check, within a few hundred
//! milliseconds of work), a second one exits at once.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use stochtower::observe::Observer;

/// Positions on the bar: fractions are drawn to 0.1 %.
const STEPS: u64 = 1000;

/// The exit status of a run stopped by Ctrl-C (128 + SIGINT, as shells report it).
pub const INTERRUPTED: u8 = 130;

/// Draws a run's progress and turns Ctrl-C into cancellation.
pub struct Terminal {
    bar: Option<ProgressBar>,
    interrupted: Arc<AtomicBool>,
}

impl Terminal {
    /// A bar on stderr when `draw` (stderr is a terminal and `--quiet` was not given), and the
    /// Ctrl-C handler installed.
    pub fn new(draw: bool) -> Self {
        let bar = draw.then(|| {
            let bar = ProgressBar::with_draw_target(Some(STEPS), ProgressDrawTarget::stderr());
            bar.set_style(
                ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:30}] {percent:>3}% eta {eta:>4} {wide_msg}",
                )
                .expect("the template is valid")
                .progress_chars("=> "),
            );
            bar.enable_steady_tick(Duration::from_millis(250));
            bar
        });
        let terminal = Self {
            bar,
            interrupted: Arc::new(AtomicBool::new(false)),
        };
        terminal.listen_for_interrupt();
        terminal
    }

    /// Whether Ctrl-C was pressed.
    pub fn was_interrupted(&self) -> bool {
        self.interrupted.load(Ordering::SeqCst)
    }

    /// Removes the bar (before the results are printed).
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }

    /// Installs the SIGINT handler before returning, so a Ctrl-C from the first moment of the
    /// run is seen; a thread waits for it.
    fn listen_for_interrupt(&self) {
        let flag = Arc::clone(&self.interrupted);
        let bar = self.bar.clone();
        let runtime = match tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
        {
            Ok(rt) => rt,
            Err(e) => {
                eprintln!("stochtower: Ctrl-C will not cancel the run: {e}");
                return;
            }
        };
        let mut interrupts = {
            let _entered = runtime.enter();
            match Interrupts::install() {
                Ok(interrupts) => interrupts,
                Err(e) => {
                    eprintln!("stochtower: Ctrl-C will not cancel the run: {e}");
                    return;
                }
            }
        };
        std::thread::spawn(move || {
            runtime.block_on(async move {
                if !interrupts.next().await {
                    return;
                }
                flag.store(true, Ordering::SeqCst);
                if let Some(bar) = &bar {
                    bar.set_message("cancelling (Ctrl-C again to quit at once)");
                }
                if interrupts.next().await {
                    if let Some(bar) = &bar {
                        bar.abandon();
                    }
                    eprintln!("stochtower: interrupted");
                    std::process::exit(i32::from(INTERRUPTED));
                }
            });
        });
    }
}

/// The process's Ctrl-C signals, received from the moment [`Interrupts::install`] returns.
struct Interrupts {
    #[cfg(unix)]
    signal: tokio::signal::unix::Signal,
}

impl Interrupts {
    /// Installs the handler (inside a Tokio runtime's context).
    fn install() -> std::io::Result<Self> {
        Ok(Self {
            #[cfg(unix)]
            signal: tokio::signal::unix::signal(tokio::signal::unix::SignalKind::interrupt())?,
        })
    }

    /// Waits for the next Ctrl-C; false when no more can come.
    async fn next(&mut self) -> bool {
        #[cfg(unix)]
        {
            self.signal.recv().await.is_some()
        }
        #[cfg(not(unix))]
        {
            tokio::signal::ctrl_c().await.is_ok()
        }
    }
}

impl Observer for Terminal {
    fn report(&self, fraction: f64, message: &str) {
        let Some(bar) = &self.bar else { return };
        bar.set_position((fraction.clamp(0.0, 1.0) * STEPS as f64).round() as u64);
        // After a Ctrl-C the bar keeps saying that it is cancelling.
        if !self.was_interrupted() {
            bar.set_message(message.to_owned());
        }
    }

    fn is_cancelled(&self) -> bool {
        self.was_interrupted()
    }
}
