//! Long calls without the GIL, stoppable with Ctrl-C.
//!
//! The work runs on a thread of its own while the calling thread waits without the GIL,
//! waking every [`POLL`] to let Python handle its signals (only the main thread receives
//! them) and to report progress to a Python callable. A `KeyboardInterrupt` (or an
//! exception raised by the progress callable) sets the stop flag that the library's runners
//! check; the work then ends without committing anything, and the exception is raised once
//! it has.

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::Duration;

/// How often the waiting thread looks at signals and progress. Ctrl-C is seen within this
/// time, and the runners stop within one of their progress calls after it.
const POLL: Duration = Duration::from_millis(50);

/// What the work and the waiting thread share.
#[derive(Debug, Default)]
pub struct Control {
    stop: AtomicBool,
    /// Progress as the bits of an `f64` (simulated seconds, or runs finished).
    progress: AtomicU64,
}

impl Control {
    /// Whether the caller asked the work to stop.
    pub fn stopped(&self) -> bool {
        self.stop.load(Ordering::SeqCst)
    }

    /// The stop flag, for the library runners that take one.
    pub fn stop_flag(&self) -> &AtomicBool {
        &self.stop
    }

    /// Report progress (simulated time [s], or runs finished).
    pub fn advance(&self, value: f64) {
        self.progress.store(value.to_bits(), Ordering::Relaxed);
    }

    fn progress(&self) -> f64 {
        f64::from_bits(self.progress.load(Ordering::Relaxed))
    }
}

/// Run `work` without the GIL on a thread of its own. `progress`, when given, is called
/// with the latest [`Control::advance`] value on each poll, holding the GIL. A Python
/// exception seen while waiting (Ctrl-C, or one raised by `progress`) stops the work and is
/// returned instead of its result.
pub fn interruptible<T, F>(
    py: Python<'_>,
    progress: Option<&Bound<'_, PyAny>>,
    work: F,
) -> PyResult<T>
where
    T: Send,
    F: FnOnce(&Control) -> T + Send,
{
    let control = Control::default();
    let mut pending: Option<PyErr> = None;
    let mut last = f64::NAN;
    // Set by the work when it ends, so the wait wakes at once rather than at the next poll.
    let done = (Mutex::new(false), Condvar::new());
    let outcome = std::thread::scope(|scope| {
        let control = &control;
        let done = &done;
        let handle = scope.spawn(move || {
            let value = work(control);
            if let Ok(mut d) = done.0.lock() {
                *d = true;
            }
            done.1.notify_all();
            value
        });
        loop {
            let finished = py.detach(|| match done.0.lock() {
                Ok(guard) => done
                    .1
                    .wait_timeout_while(guard, POLL, |d| !*d)
                    .map_or(true, |(d, _)| *d),
                // A poisoned lock: the work panicked; the join below reports it.
                Err(_) => true,
            }) || handle.is_finished();
            if pending.is_none() {
                if let Err(e) = py.check_signals() {
                    control.stop.store(true, Ordering::SeqCst);
                    pending = Some(e);
                } else if let Some(callback) = progress {
                    let value = control.progress();
                    if value.to_bits() != last.to_bits() {
                        last = value;
                        if let Err(e) = callback.call1((value,)) {
                            control.stop.store(true, Ordering::SeqCst);
                            pending = Some(e);
                        }
                    }
                }
            }
            if finished {
                break;
            }
        }
        py.detach(|| handle.join())
    });
    if let Some(e) = pending {
        return Err(e);
    }
    outcome.map_err(|panic| {
        let what = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown".into());
        PyRuntimeError::new_err(format!(
            "internal error in epicycle ({what}); please report it with the inputs that caused it"
        ))
    })
}
