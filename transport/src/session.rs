//! The one place a Zenoh session is built: the common options every process takes (`--connect`,
//! `--listen`, `--config FILE` for a full Zenoh JSON5 configuration), with multicast scouting
//! always disabled (it would leave the machine).

use std::path::PathBuf;
use thiserror::Error;

/// Zenoh options shared by every process.
#[derive(clap::Args, Clone, Debug, Default, PartialEq, Eq)]
pub struct ZenohArgs {
    /// An endpoint to connect to, such as tcp/127.0.0.1:7447 (repeatable).
    #[arg(long = "connect", value_name = "ENDPOINT", value_parser = parse_endpoint)]
    pub connect: Vec<String>,
    /// An endpoint to listen on, such as tcp/127.0.0.1:7447 (repeatable).
    #[arg(long = "listen", value_name = "ENDPOINT", value_parser = parse_endpoint)]
    pub listen: Vec<String>,
    /// A Zenoh JSON5 configuration file (TLS, authentication, access control); --connect and
    /// --listen are applied on top of it.
    #[arg(long = "config", value_name = "FILE", value_parser = parse_config_file)]
    pub config: Option<PathBuf>,
}

/// An endpoint as Zenoh reads it, checked when the command line is parsed.
/// The links this build carries: plain TCP, and QUIC for mutual TLS (Zenoh's TLS link reads and
/// writes one TLS connection from two tasks at once: docs/reliability.md).
const LINKS: [&str; 2] = ["tcp", "quic"];

fn parse_endpoint(text: &str) -> Result<String, String> {
    let endpoint = text.parse::<zenoh::config::EndPoint>().map_err(|_| {
        format!("{text:?} is not an endpoint: use <protocol>/<address>, such as tcp/127.0.0.1:7447")
    })?;
    let protocol = endpoint.protocol();
    if !LINKS.contains(&protocol.as_str()) {
        return Err(format!(
            "{text:?}: this build carries tcp/ and quic/ links, not {protocol}/ (mutual TLS goes over quic/)"
        ));
    }
    Ok(text.to_string())
}

fn parse_config_file(text: &str) -> Result<PathBuf, String> {
    let path = PathBuf::from(text);
    if path.is_file() {
        Ok(path)
    } else {
        Err(format!("{text} is not a file"))
    }
}

impl ZenohArgs {
    /// Listening on one endpoint, connecting nowhere.
    pub fn listening(endpoint: &str) -> ZenohArgs {
        ZenohArgs { listen: vec![endpoint.to_string()], ..ZenohArgs::default() }
    }

    /// Connecting to one endpoint, listening nowhere.
    pub fn connecting(endpoint: &str) -> ZenohArgs {
        ZenohArgs { connect: vec![endpoint.to_string()], ..ZenohArgs::default() }
    }
}

#[derive(Debug, Error)]
#[error("zenoh configuration: {0}")]
pub struct SessionError(String);

/// A Zenoh operation that failed, with what was being done.
#[derive(Debug, Error)]
#[error("{what}: {message}")]
pub struct TransportError {
    pub(crate) what: &'static str,
    pub(crate) message: String,
}

/// For `map_err`: names the failed operation.
pub fn transport_error(what: &'static str) -> impl Fn(zenoh::Error) -> TransportError {
    move |e| TransportError { what, message: e.to_string() }
}

fn endpoints_json(endpoints: &[String]) -> String {
    let quoted: Vec<String> = endpoints.iter().map(|e| format!("{e:?}")).collect();
    format!("[{}]", quoted.join(","))
}

/// The configuration these options describe. Multicast scouting is switched off whatever a
/// configuration file says, and nothing listens unless asked to.
pub fn zenoh_config(args: &ZenohArgs) -> Result<zenoh::Config, SessionError> {
    let error = |what: &str, e: zenoh::Error| SessionError(format!("{what}: {e}"));
    let mut config = match &args.config {
        Some(path) => {
            zenoh::Config::from_file(path).map_err(|e| error(&path.display().to_string(), e))?
        }
        None => zenoh::Config::default(),
    };
    if config.get_json("scouting/multicast/enabled").is_ok_and(|v| v.trim() == "true") {
        tracing::warn!("multicast scouting is enabled in the configuration file; disabling it");
    }
    config.insert_json5("scouting/multicast/enabled", "false").map_err(|e| error("scouting", e))?;
    if !args.connect.is_empty() {
        config
            .insert_json5("connect/endpoints", &endpoints_json(&args.connect))
            .map_err(|e| error("--connect", e))?;
    }
    // Zenoh's own default listens on every interface; without --listen (or a file that says
    // otherwise) a process listens nowhere and only connects.
    if !args.listen.is_empty() || args.config.is_none() {
        config
            .insert_json5("listen/endpoints", &endpoints_json(&args.listen))
            .map_err(|e| error("--listen", e))?;
    }
    Ok(config)
}

fn opening(e: zenoh::Error) -> SessionError {
    SessionError(format!("opening the session: {e}"))
}

/// Opens a session from the common options.
pub async fn open_session(args: &ZenohArgs) -> Result<zenoh::Session, SessionError> {
    zenoh::open(zenoh_config(args)?).await.map_err(opening)
}

/// Opens a session from the common options, blocking the calling thread (the processes' main
/// loops are synchronous; Zenoh runs its own runtime).
pub fn open_session_blocking(args: &ZenohArgs) -> Result<zenoh::Session, SessionError> {
    use zenoh::Wait;
    zenoh::open(zenoh_config(args)?).wait().map_err(opening)
}
