//! What every subcommand shares: exit codes, warnings and writing outputs safely.

use accelcal::Error;
use std::path::Path;

/// Exit code for an error: 2 when the user's input or request is at fault, 1 otherwise.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    match e.downcast_ref::<Error>() {
        Some(err) if !err.is_bad_input() => 1,
        Some(_) => 2,
        None if e.downcast_ref::<UsageError>().is_some() => 2,
        None => 1,
    }
}

/// A bad request that clap cannot see (conflicting options, unknown names).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

/// Fails with a usage error.
pub fn usage<T>(message: impl Into<String>) -> anyhow::Result<T> {
    Err(UsageError(message.into()).into())
}

/// Prints a warning on stderr.
pub fn warn(message: &str) {
    eprintln!("accelcal: warning: {message}");
}

/// Writes `text` to a new file `path` (refusing to overwrite unless `force`).
pub fn write_file(path: &Path, text: &str, force: bool) -> anyhow::Result<()> {
    accelcal::io::write_new(path, text.as_bytes(), force)?;
    Ok(())
}
