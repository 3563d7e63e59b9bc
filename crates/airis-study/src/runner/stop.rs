//! Stopping on a signal: `SIGTERM` or `SIGUSR1` (Slurm's `--signal` before a time
//! limit, a preemption, `scancel --signal`) sets a flag, and a run that sees it after
//! an iteration writes its checkpoint and stops with [`StudyError::Stopped`], so that
//! the requeued task resumes from that point and loses nothing. A second signal of
//! either kind exits at once (status 1), so a process that is not training (flying
//! the planners, evaluating) still stops when asked twice. The handlers are installed
//! once, by the first run of the process; before that (and off Unix) a signal keeps
//! its default action.

use crate::error::StudyError;
use std::sync::Arc;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};

/// The exit status of a run stopped by a signal after writing its checkpoint
/// (`EX_TEMPFAIL`): the scripts requeue it.
pub const STOPPED_EXIT_CODE: u8 = 75;

static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();

/// Installs the handlers (once) and returns the flag they set.
pub(crate) fn flag() -> Result<&'static Arc<AtomicBool>, StudyError> {
    if let Some(f) = FLAG.get() {
        return Ok(f);
    }
    let f = Arc::new(AtomicBool::new(false));
    #[cfg(unix)]
    for sig in [signal_hook::consts::SIGTERM, signal_hook::consts::SIGUSR1] {
        let err = |e: std::io::Error| StudyError::Parse {
            reason: format!("cannot install the handler of signal {sig}: {e}"),
        };
        // A second signal, while the first is still waiting for an iteration to end
        // (a long evaluation, the planners), exits at once with status 1.
        signal_hook::flag::register_conditional_shutdown(sig, 1, Arc::clone(&f)).map_err(err)?;
        signal_hook::flag::register(sig, Arc::clone(&f)).map_err(err)?;
    }
    Ok(FLAG.get_or_init(|| f))
}

/// Whether a stop signal has arrived.
pub(crate) fn requested() -> bool {
    FLAG.get().is_some_and(|f| f.load(Ordering::SeqCst))
}
