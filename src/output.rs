//! What every subcommand shares: exit codes, warnings, and its outputs.
//!
//! A command names all its outputs in an [`Outputs`] before it does any work, so that a bad
//! path (an existing file without `--force`, a missing folder, an output that is also an
//! input, the same file twice) is refused at once; at the end [`Outputs::commit`] writes them
//! all or none. The file-level rules (temporary file, no-clobber rename, devices written in
//! place, `-` for standard output) are those of [`accelcal::io::write`].
//!
//! [`install_handlers`] makes the process end cleanly whatever happens around it: SIGINT,
//! SIGTERM and SIGHUP remove the temporary files and what the command had written before
//! exiting (a command that must say what it kept, like `record`, takes them over with
//! [`on_signal`]); a closed standard output
//! (`accelcal … | head`) ends the command quietly, as for any Unix tool; any other failure to
//! print (a full disk behind `>`) is an error exit that removes the outputs written so far.

use accelcal::Error;
use accelcal::io::write::{STDIN, Staged, Target, create_live, remove_temporaries_then};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Exit code for an error: 2 when the user's input or request is at fault, 1 otherwise.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    match e.downcast_ref::<Error>() {
        Some(err) if !err.is_bad_input() => 1,
        Some(_) => 2,
        None if e.downcast_ref::<UsageError>().is_some() => 2,
        None => e
            .downcast_ref::<Interrupted>()
            .map_or(1, |i| (128 + i.signal).clamp(0, 255) as u8),
    }
}

/// A bad request that clap cannot see (conflicting options, unknown names).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

/// A command stopped by a signal after saying what it kept: exit code 128 + the signal.
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
pub struct Interrupted {
    /// The signal's number.
    pub signal: i32,
    /// What was kept and what to do next.
    pub message: String,
}

/// Fails with a usage error.
pub fn usage<T>(message: impl Into<String>) -> anyhow::Result<T> {
    Err(UsageError(message.into()).into())
}

/// Prints a warning on stderr.
pub fn warn(message: &str) {
    eprintln!("accelcal: warning: {message}");
}

/// Files and folders this process created, removed again by [`abandon`] when the command
/// fails after writing them.
static CREATED: Mutex<Vec<Created>> = Mutex::new(Vec::new());

enum Created {
    File(PathBuf),
    Folder(PathBuf),
}

fn created() -> std::sync::MutexGuard<'static, Vec<Created>> {
    CREATED.lock().unwrap_or_else(|p| p.into_inner())
}

/// Removes what this process created (new output files, then the folders made for them if
/// they are empty): the command failed, so it leaves none of its outputs. Files replaced
/// with `--force` are not listed (their old content is gone either way).
pub fn abandon() {
    let mut list = created();
    while let Some(c) = list.pop() {
        let _ = match c {
            Created::File(p) => std::fs::remove_file(p),
            Created::Folder(p) => std::fs::remove_dir(p),
        };
    }
}

/// Every output of one command, checked before the work and written all or nothing.
pub struct Outputs {
    force: bool,
    inputs: Vec<PathBuf>,
    targets: Vec<Target>,
}

impl Outputs {
    /// Outputs of a command that reads `inputs` (none of which may be an output); existing
    /// files are replaced only when `force`.
    pub fn new(force: bool, inputs: &[&Path]) -> Outputs {
        Outputs {
            force,
            inputs: inputs.iter().map(|p| p.to_path_buf()).collect(),
            targets: Vec::new(),
        }
    }

    /// Counts standard input among the inputs when it is a regular file (`cmd - < FILE`), so
    /// that no output can be that file.
    pub fn reading_stdin(&mut self) {
        if std::fs::metadata(STDIN).is_ok_and(|m| m.is_file()) {
            self.inputs.push(PathBuf::from(STDIN));
        }
    }

    /// True when `path` is one of the outputs.
    pub fn has(&self, path: &Path) -> bool {
        self.targets.iter().any(|t| t.path() == path)
    }

    /// Drops the output `path` (added, but the command has nothing to write there), so that
    /// [`Outputs::commit`] takes one content fewer.
    pub fn forget(&mut self, path: &Path) {
        self.targets.retain(|t| t.path() != path);
    }

    /// Opens the output `path` (added already) to be written as the command runs, as
    /// [`accelcal::io::write::create_live`] says; true when the file is new.
    pub fn open_live(&self, path: &Path) -> anyhow::Result<(std::fs::File, bool)> {
        let target = self
            .targets
            .iter()
            .find(|t| t.path() == path)
            .ok_or_else(|| anyhow::anyhow!("internal error: {} was not checked", path.display()))?;
        Ok(create_live(target)?)
    }

    /// Checks one more output (`-` for standard output); its content is the next one given
    /// to [`Outputs::commit`].
    pub fn add(&mut self, path: &Path) -> anyhow::Result<()> {
        let inputs: Vec<&Path> = self.inputs.iter().map(PathBuf::as_path).collect();
        let target = Target::check(path, self.force, &inputs)?;
        if let Some(other) = self.targets.iter().find(|t| t.same_as(&target)) {
            return usage(if target == Target::Stdout {
                "only one output can go to standard output (-)".to_string()
            } else {
                format!(
                    "{} and {} are the same file: give each output its own",
                    other.path().display(),
                    path.display()
                )
            });
        }
        self.targets.push(target);
        Ok(())
    }

    /// Checks the files `names` in folder `dir`, creating the folder (and its parents) now
    /// if it is missing; a failed command removes the folders it created if they are empty.
    pub fn add_in_folder(&mut self, dir: &Path, names: &[&str]) -> anyhow::Result<()> {
        let mut missing = Vec::new();
        let mut d = Some(dir);
        while let Some(p) = d.filter(|p| !p.as_os_str().is_empty() && !p.exists()) {
            missing.push(p.to_path_buf());
            d = p.parent();
        }
        std::fs::create_dir_all(dir).map_err(|error| Error::Io {
            path: dir.to_path_buf(),
            error,
        })?;
        created().extend(missing.into_iter().rev().map(Created::Folder));
        for name in names {
            self.add(&dir.join(name))?;
        }
        Ok(())
    }

    /// True when one of the outputs is standard output.
    pub fn uses_stdout(&self) -> bool {
        self.targets.contains(&Target::Stdout)
    }

    /// Writes `contents[i]` to the i-th output added: first every file into its temporary
    /// file (where a full disk shows), then the renames, then standard output and devices.
    /// On any failure nothing new is left behind.
    pub fn commit<T: AsRef<[u8]>>(self, contents: &[T]) -> anyhow::Result<()> {
        if contents.len() != self.targets.len() {
            anyhow::bail!(
                "internal error: {} outputs were checked but {} were produced",
                self.targets.len(),
                contents.len()
            );
        }
        let mut staged: Vec<Staged> = Vec::new();
        for (t, c) in self.targets.iter().zip(contents) {
            if let Some(s) = t.stage(c.as_ref())? {
                staged.push(s);
            }
        }
        for s in staged {
            let path = s.path().to_path_buf();
            let replaces = s.replaces();
            if let Err(e) = s.commit() {
                abandon();
                return Err(e.into());
            }
            if !replaces {
                created().push(Created::File(path));
            }
        }
        for (t, c) in self.targets.iter().zip(contents) {
            if !matches!(t, Target::File { .. })
                && let Err(e) = t.write_direct(c.as_ref())
            {
                abandon();
                return Err(e.into());
            }
        }
        Ok(())
    }
}

/// Writes `text` to a new file `path` (refusing to overwrite unless `force`) for a command
/// with a single output and no inputs that could collide with it.
// Unused by the commands here, which all check their outputs before working; kept for
// commands whose output is known only at the end.
#[allow(dead_code)]
pub fn write_file(path: &Path, text: &str, force: bool) -> anyhow::Result<()> {
    let mut outputs = Outputs::new(force, &[]);
    outputs.add(path)?;
    outputs.commit(&[text])
}

/// What a command does on a signal instead of the default, returning true when it has taken
/// care of it (see [`on_signal`]).
type SignalHook = Box<dyn FnMut(i32) -> bool + Send>;

static ON_SIGNAL: Mutex<Option<SignalHook>> = Mutex::new(None);

/// Hands SIGINT, SIGTERM and SIGHUP to `hook` (a command that must say what it kept, like
/// `record`); when it returns false the default applies: remove the outputs, exit 128 + N.
pub fn on_signal(hook: impl FnMut(i32) -> bool + Send + 'static) {
    *ON_SIGNAL.lock().unwrap_or_else(|p| p.into_inner()) = Some(Box::new(hook));
}

/// std's message when `println!` cannot write to standard output.
const PRINT_FAILED: &str = "failed printing to stdout: ";

/// Installs the process-wide handlers described in the module documentation.
pub fn install_handlers() {
    // SAFETY: setting a signal's disposition to the default before any thread starts.
    // Rust ignores SIGPIPE, which turns a closed pipe into a panic in println!; the default
    // ends the process silently, as `accelcal … | head` expects.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    match signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) {
        Ok(mut signals) => {
            std::thread::spawn(move || {
                for signal in signals.forever() {
                    let handled = ON_SIGNAL
                        .lock()
                        .unwrap_or_else(|p| p.into_inner())
                        .as_mut()
                        .is_some_and(|hook| hook(signal));
                    if handled {
                        continue;
                    }
                    remove_temporaries_then(|_| {
                        abandon();
                        eprintln!("accelcal: interrupted: no output written");
                        std::process::exit(128 + signal);
                    });
                }
            });
        }
        Err(e) => warn(&format!(
            "cannot watch for interruptions ({e}): an interrupted run may leave temporary \
             files ending in {}",
            accelcal::io::write::TEMP_SUFFIX
        )),
    }
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let message = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if let Some(why) = message.strip_prefix(PRINT_FAILED) {
            eprintln!("accelcal: error: standard output: {why}");
            remove_temporaries_then(|_| {
                abandon();
                // Exit 2 like every other failure to write a file (accelcal::Error::Io).
                std::process::exit(2);
            });
        }
        default_hook(info);
    }));
}
