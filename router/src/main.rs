//! The `tennis-router` binary: the Zenoh router of the many-machine topology (docs/distributed.md),
//! configured like every process (`--listen`, `--config`; multicast scouting always off). With
//! the configuration `launch/zenoh/secure.sh` writes, it admits only certificates of the run's CA
//! and enforces each role's access control; every refused connection and denied message is
//! logged, and nothing that was allowed (the default filter; `RUST_LOG` replaces the levels).

use clap::Parser;
use tennis_process::{exit_bad_input, init_logs_filtered, Shutdown};
use tennis_transport::{zenoh_config, ZenohArgs};
use zenoh::Wait;

/// Zenoh's TLS listener logs a refused handshake at debug level, and its access control a denied
/// message at trace level.
const ROUTER_LOG_FILTER: &str =
    "info,zenoh=warn,zenoh_link_tls=debug,zenoh::net::routing::interceptor::access_control=trace";

/// At that level the access control also logs every message it allows (hundreds a second): only
/// refusals are kept.
fn allowed_message(target: &str, message: &str) -> bool {
    target.starts_with("zenoh::net::routing::interceptor::access_control")
        && (message.contains(" is authorized to ") || message.contains("caching permissions"))
}

#[derive(Parser)]
#[command(
    name = "tennis-router",
    about = "Route tennis-rl's messages between machines, with TLS and access control"
)]
struct Cli {
    #[command(flatten)]
    zenoh: ZenohArgs,
    /// Log as JSON lines.
    #[arg(long)]
    log_json: bool,
}

fn main() {
    let cli = Cli::parse();
    init_logs_filtered(ROUTER_LOG_FILTER, cli.log_json, Some(allowed_message));
    let mut config = zenoh_config(&cli.zenoh).unwrap_or_else(|e| exit_bad_input(e));
    config.insert_json5("mode", "\"router\"").unwrap_or_else(|e| exit_bad_input(e));
    let shutdown = Shutdown::on_signals().unwrap_or_else(|e| exit_bad_input(e));
    let listening = config.get_json("listen/endpoints").unwrap_or_default();
    let session = zenoh::open(config).wait().unwrap_or_else(|e| exit_bad_input(e));
    tracing::info!(zid = %session.zid(), listen = %listening, "routing");
    while !shutdown.requested() {
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    if let Err(e) = session.close().wait() {
        tracing::warn!("closing the session: {e}");
    }
    tracing::info!("stopped");
}
