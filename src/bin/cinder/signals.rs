//! Ctrl-C and SIGTERM for the commands that stop cleanly (`train`, `sweep`, `tune`): the flag
//! they check, and the exit status they end with.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Exit status after SIGINT or SIGTERM stopped training, a sweep or a study (128 + SIGINT, as
/// shells report it).
pub const INTERRUPTED_EXIT: i32 = 130;

/// Makes SIGINT and SIGTERM set the returned flag, which training checks once per update, and
/// print `cinder: {stopping} (again to quit at once)`; a second signal exits at once
/// (checkpoints are written atomically, so none is left half written).
pub fn stop_on_signals(stopping: &'static str) -> Result<Arc<AtomicBool>, String> {
    let flag = Arc::new(AtomicBool::new(false));
    let handler_flag = Arc::clone(&flag);
    ctrlc::set_handler(move || {
        if handler_flag.swap(true, Ordering::Relaxed) {
            std::process::exit(INTERRUPTED_EXIT);
        }
        eprintln!("cinder: {stopping} (again to quit at once)");
    })
    .map_err(|e| format!("installing the Ctrl-C handler: {e}"))?;
    Ok(flag)
}
