//! Every process's logs: human-readable or JSON lines on standard error, `RUST_LOG` to filter.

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
