//! What every process shares besides its Zenoh session: its logs (human-readable or JSON lines,
//! `RUST_LOG` to filter) and the shutdown request it obeys: Ctrl-C (SIGINT) or SIGTERM sets a flag
//! that the process's main loop checks between steps, so it can finish its work (a final
//! checkpoint, a last batch, a report) and exit 0. A second signal exits at once.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use tokio::signal::unix::{signal, SignalKind};

/// Zenoh's own information lines are many; its warnings and errors still show.
const DEFAULT_LOG_FILTER: &str = "info,zenoh=warn";

/// Logs to standard error, as JSON lines if asked.
pub fn init_logs(json: bool) {
    init_logs_filtered(DEFAULT_LOG_FILTER, json, None);
}

/// Logs to standard error with a filter of the process's own where `RUST_LOG` is not set, leaving
/// out the events `unwanted(target, message)` picks, if given (what a target's level alone cannot
/// tell). The levels stay a global filter, so what they leave out costs nothing at its call site.
pub fn init_logs_filtered(
    default_filter: &str,
    json: bool,
    unwanted: Option<fn(&str, &str) -> bool>,
) {
    use std::io::IsTerminal;
    use tracing_subscriber::layer::SubscriberExt;
    use tracing_subscriber::util::SubscriberInitExt;
    let levels = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(default_filter));
    let logs = tracing_subscriber::fmt()
        .with_env_filter(levels)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal());
    let leave_out = unwanted.map(Unwanted);
    if json {
        logs.json().finish().with(leave_out).init();
    } else {
        logs.finish().with(leave_out).init();
    }
}

/// A layer that leaves out events by their target and message.
struct Unwanted(fn(&str, &str) -> bool);

impl<S: tracing::Subscriber> tracing_subscriber::Layer<S> for Unwanted {
    fn event_enabled(
        &self,
        event: &tracing::Event<'_>,
        _: tracing_subscriber::layer::Context<'_, S>,
    ) -> bool {
        struct Message(String);
        impl tracing::field::Visit for Message {
            fn record_debug(&mut self, field: &tracing::field::Field, value: &dyn std::fmt::Debug) {
                if field.name() == "message" {
                    self.0 = format!("{value:?}");
                }
            }
        }
        let mut message = Message(String::new());
        event.record(&mut message);
        !(self.0)(event.metadata().target(), &message.0)
    }
}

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
