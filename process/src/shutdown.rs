//! The shutdown request every process obeys: Ctrl-C (SIGINT) or SIGTERM sets a flag that the
//! process's main loop checks between steps, so it can finish its work (a final checkpoint, a
//! last batch, a report) and exit 0. A second signal exits at once.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use tokio::signal::unix::{signal, SignalKind};

/// Exit status after a second signal: 128 + SIGINT, as shells report an interrupted process.
const FORCED_EXIT: i32 = 130;

#[derive(Clone, Debug, Default)]
pub struct Shutdown(Arc<AtomicBool>);

impl Shutdown {
    /// Listens for SIGINT and SIGTERM on a thread of its own.
    pub fn on_signals() -> std::io::Result<Shutdown> {
        let shutdown = Shutdown::default();
        let runtime = tokio::runtime::Builder::new_current_thread().enable_io().build()?;
        let (mut interrupt, mut terminate) = runtime.block_on(async {
            Ok::<_, std::io::Error>((
                signal(SignalKind::interrupt())?,
                signal(SignalKind::terminate())?,
            ))
        })?;
        let flag = shutdown.clone();
        std::thread::Builder::new().name("signals".into()).spawn(move || {
            runtime.block_on(async move {
                for _ in 0..2 {
                    tokio::select! {
                        _ = interrupt.recv() => {}
                        _ = terminate.recv() => {}
                    }
                    if flag.requested() {
                        tracing::warn!("second signal: exiting now");
                        std::process::exit(FORCED_EXIT);
                    }
                    tracing::info!("shutdown requested: finishing");
                    flag.request();
                }
            })
        })?;
        Ok(shutdown)
    }

    /// Asks the process to stop (what a signal does).
    fn request(&self) {
        self.0.store(true, Ordering::SeqCst);
    }

    pub fn requested(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}
