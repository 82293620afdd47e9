//! The per-user Symbolica lock.
//!
//! Unlicensed Symbolica allows one Symbolica thread per user: a second thread or process
//! aborts. Every process that reaches Symbolica through this crate (the xtask, the tests that
//! derive, the fuzzer, the benchmark's children) first takes an exclusive lock on one file in a
//! place the user owns, and holds it until it exits, so concurrent runs queue instead of
//! aborting. It is the one piece of IO in this crate.
//!
//! The lock is an advisory `flock`, so shell scripts can share it:
//! `flock "$(lagrange lock path)" cargo …`.

use std::fs::File;
use std::path::PathBuf;
use std::sync::OnceLock;

static HELD: OnceLock<Option<File>> = OnceLock::new();

/// The lock file: `$XDG_RUNTIME_DIR/lagrange/symbolica.lock`, else
/// `$HOME/.cache/lagrange/symbolica.lock`, else one named after the user in the temporary
/// directory.
pub fn lock_path() -> PathBuf {
    let non_empty = |name: &str| std::env::var_os(name).filter(|value| !value.is_empty()).map(PathBuf::from);
    if let Some(runtime) = non_empty("XDG_RUNTIME_DIR") {
        return runtime.join("lagrange").join("symbolica.lock");
    }
    if let Some(home) = non_empty("HOME") {
        return home.join(".cache").join("lagrange").join("symbolica.lock");
    }
    let user = std::env::var("USER").or_else(|_| std::env::var("USERNAME")).unwrap_or_else(|_| "user".into());
    std::env::temp_dir().join(format!("lagrange-{user}-symbolica.lock"))
}

/// Takes the per-user lock for the rest of this process, waiting for another holder to exit.
///
/// Idempotent and cheap after the first call. When the lock file cannot be opened at all (a
/// read-only home, say) it warns once and goes on unlocked: a missing lock only risks the abort
/// it exists to prevent.
pub fn hold_symbolica_lock() {
    HELD.get_or_init(|| {
        let path = lock_path();
        let opened = path
            .parent()
            .map_or(Ok(()), std::fs::create_dir_all)
            .and_then(|()| File::options().create(true).truncate(false).write(true).open(&path));
        let file = match opened {
            Ok(file) => file,
            Err(error) => {
                eprintln!("warning: cannot open the Symbolica lock {}: {error}; going on unlocked", path.display());
                return None;
            }
        };
        if file.try_lock().is_err() {
            eprintln!("waiting for another process that runs Symbolica to finish (lock {})", path.display());
            if let Err(error) = file.lock() {
                eprintln!("warning: cannot take the Symbolica lock {}: {error}; going on unlocked", path.display());
                return None;
            }
        }
        Some(file)
    });
}
