//! The per-user cache the solves are kept in (`$TENNIS_RL_CACHE`, else `$XDG_CACHE_HOME/tennis-rl`
//! or `~/.cache/tennis-rl`, as libtorch is), and the MessagePack files the players and the values
//! are kept as there.

use serde::de::DeserializeOwned;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The per-user cache: `$TENNIS_RL_CACHE` (default `$XDG_CACHE_HOME/tennis-rl`, or
/// `~/.cache/tennis-rl`), as for libtorch.
pub fn cache_root() -> PathBuf {
    std::env::var_os("TENNIS_RL_CACHE").map(PathBuf::from).unwrap_or_else(|| {
        let base = std::env::var_os("XDG_CACHE_HOME").map(PathBuf::from).unwrap_or_else(|| {
            PathBuf::from(std::env::var_os("HOME").unwrap_or_else(|| ".".into())).join(".cache")
        });
        base.join("tennis-rl")
    })
}

/// Writes `value` to `path` as MessagePack, aside first and then moved in place, so that a reader
/// never sees half a file; `what` names it in errors.
pub(crate) fn save(path: &Path, value: &impl Serialize, what: &str) -> Result<(), String> {
    let bytes = rmp_serde::to_vec(value).map_err(|e| format!("encoding {what}: {e}"))?;
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
    }
    let partial = path.with_extension("partial");
    std::fs::write(&partial, bytes).map_err(|e| format!("{}: {e}", partial.display()))?;
    std::fs::rename(&partial, path).map_err(|e| format!("{}: {e}", path.display()))
}

/// Reads what `save` wrote; `what` names it in errors ("not {what}").
pub(crate) fn load<T: DeserializeOwned>(path: &Path, what: &str) -> Result<T, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    rmp_serde::from_slice(&bytes).map_err(|e| format!("{}: not {what} ({e})", path.display()))
}
