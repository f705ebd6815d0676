//! Writing outputs without ever destroying a user's data.
//!
//! An output is decided on ([`Target::check`]) before any work starts: `-` is standard output;
//! an existing device or FIFO is written in place (never replaced by a regular file); anything
//! else is a regular file, written under a temporary name beside it ([`Staged`]) and renamed
//! into place only when complete. Without `force` the rename refuses an existing file
//! atomically (`renameat2(RENAME_NOREPLACE)` through `tempfile`), so two runs started together
//! cannot both believe they wrote the same file. An output that is one of the command's inputs
//! is refused even with `force`.
//!
//! A new output gets the mode the user's umask gives (`0666 & !umask`, like `>` in a shell);
//! a file replaced with `force` keeps its own mode.
//!
//! Temporary files live in a process-wide list so that a signal handler can remove them
//! ([`remove_temporaries`]); their names start with `.` and end in `.accelcal-tmp`, so no
//! reader takes them for an output.

use crate::error::{Error, Result};
use std::ffi::OsString;
use std::fs;
use std::io::Write;
use std::os::unix::fs::{FileTypeExt, MetadataExt};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The name an output of `-` has: standard output.
pub const STDOUT: &str = "-";

/// The suffix of every temporary file accelcal writes.
pub const TEMP_SUFFIX: &str = ".accelcal-tmp";

/// The input name that stands for standard input (when it is a file, an output must not be
/// that file either).
pub const STDIN: &str = "/dev/stdin";

/// How an input is named in a message.
fn input_name(input: &Path) -> String {
    if input == Path::new(STDIN) {
        "standard input".into()
    } else {
        input.display().to_string()
    }
}

/// Where one output goes, decided before the command does any work.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Target {
    /// `-`: the command's standard output.
    Stdout,
    /// An existing character device, FIFO or socket: opened and written in place, never
    /// replaced.
    InPlace(PathBuf),
    /// A regular file, written beside itself under a temporary name and renamed into place.
    File {
        /// The file as the user named it (for messages).
        path: PathBuf,
        /// The file to create or replace: `path` with its folder (and a symbolic link to an
        /// existing file) resolved.
        resolved: PathBuf,
        /// True when `resolved` exists and `force` allows replacing it.
        replace: bool,
    },
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |error| Error::Io {
        path: path.to_path_buf(),
        error,
    }
}

fn refused(path: &Path, why: &str) -> Error {
    Error::File {
        file: path.display().to_string(),
        message: why.to_string(),
    }
}

impl Target {
    /// Decides where `path` is written by a command that reads `inputs`: refuses an existing
    /// regular file unless `force`, a folder, a block device, a missing folder, and any file
    /// that is also one of `inputs` (even with `force`).
    pub fn check(path: &Path, force: bool, inputs: &[&Path]) -> Result<Target> {
        if path.as_os_str() == STDOUT {
            return Ok(Target::Stdout);
        }
        let name = path
            .file_name()
            .ok_or_else(|| refused(path, "not a file name"))?;
        match fs::metadata(path) {
            Ok(meta) => {
                for input in inputs {
                    if let Ok(im) = fs::metadata(input)
                        && im.dev() == meta.dev()
                        && im.ino() == meta.ino()
                    {
                        return Err(refused(
                            path,
                            &format!(
                                "is also the input {}: an output never replaces an input",
                                input_name(input)
                            ),
                        ));
                    }
                }
                let kind = meta.file_type();
                if kind.is_dir() {
                    return Err(refused(path, "is a folder, not a file"));
                }
                if kind.is_block_device() {
                    return Err(refused(
                        path,
                        "is a block device: accelcal does not write disks",
                    ));
                }
                if kind.is_char_device() || kind.is_fifo() || kind.is_socket() {
                    return Ok(Target::InPlace(path.to_path_buf()));
                }
                if !force {
                    return Err(Error::Exists(path.to_path_buf()));
                }
                // Through a symbolic link, replace the file it points to, not the link.
                let resolved = fs::canonicalize(path).map_err(io_error(path))?;
                Ok(Target::File {
                    path: path.to_path_buf(),
                    resolved,
                    replace: true,
                })
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                if fs::symlink_metadata(path).is_ok() {
                    return Err(refused(path, "is a symbolic link to nothing"));
                }
                let dir = folder_of(path);
                let dir_meta = fs::metadata(dir).map_err(|error| {
                    refused(
                        path,
                        &format!("cannot write into the folder {}: {error}", dir.display()),
                    )
                })?;
                if !dir_meta.is_dir() {
                    return Err(refused(path, &format!("{} is not a folder", dir.display())));
                }
                let dir = fs::canonicalize(dir).map_err(io_error(path))?;
                // Prove now, before the work, that a file can be made there.
                Staged::new_in(&dir, name, path)?;
                Ok(Target::File {
                    path: path.to_path_buf(),
                    resolved: dir.join(name),
                    replace: false,
                })
            }
            Err(error) => Err(Error::Io {
                path: path.to_path_buf(),
                error,
            }),
        }
    }

    /// The path as the user named it (`-` for standard output).
    pub fn path(&self) -> &Path {
        match self {
            Target::Stdout => Path::new(STDOUT),
            Target::InPlace(p) => p,
            Target::File { path, .. } => path,
        }
    }

    /// The same file as `other`, so the two would overwrite each other.
    pub fn same_as(&self, other: &Target) -> bool {
        match (self, other) {
            (Target::Stdout, Target::Stdout) => true,
            (Target::InPlace(a), Target::InPlace(b)) => same_file(a, b),
            (Target::File { resolved: a, .. }, Target::File { resolved: b, .. }) => a == b,
            _ => false,
        }
    }

    /// Writes `bytes` to this target at once (a single output; see [`Staged`] for several
    /// outputs that must all succeed or all fail).
    pub fn write(&self, bytes: &[u8]) -> Result<()> {
        match self {
            Target::File { .. } => self.stage(bytes)?.expect("a file stages").commit(),
            _ => self.write_direct(bytes),
        }
    }

    /// For a file: its content written to a temporary file beside it, not yet renamed. For
    /// standard output and devices: None (they are written with [`Target::write_direct`]).
    pub fn stage(&self, bytes: &[u8]) -> Result<Option<Staged>> {
        let Target::File {
            path,
            resolved,
            replace,
        } = self
        else {
            return Ok(None);
        };
        let name = resolved.file_name().expect("checked in Target::check");
        let mut staged = Staged::new_in(folder_of(resolved), name, path)?;
        staged.replace = *replace;
        staged.resolved = resolved.clone();
        let file = staged.file.as_mut().expect("a new staged file");
        if *replace {
            keep_mode(resolved, file.as_file()).map_err(io_error(path))?;
        }
        file.write_all(bytes)
            .and_then(|()| file.as_file().sync_all())
            .map_err(io_error(path))?;
        Ok(Some(staged))
    }

    /// Writes `bytes` to standard output or into an existing device or FIFO.
    pub fn write_direct(&self, bytes: &[u8]) -> Result<()> {
        match self {
            Target::Stdout => {
                let mut out = std::io::stdout().lock();
                out.write_all(bytes)
                    .and_then(|()| out.flush())
                    .map_err(io_error(Path::new("standard output")))
            }
            Target::InPlace(path) => fs::OpenOptions::new()
                .write(true)
                .open(path)
                .and_then(|mut f| f.write_all(bytes).and_then(|()| f.flush()))
                .map_err(io_error(path)),
            Target::File { .. } => self.write(bytes),
        }
    }
}

/// The folder a relative or absolute file name lives in (`.` for a bare name).
fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (fs::metadata(a), fs::metadata(b)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

/// Gives `file` the mode of the existing file at `old` (a replacement keeps the mode the user
/// chose).
fn keep_mode(old: &Path, file: &fs::File) -> std::io::Result<()> {
    file.set_permissions(fs::metadata(old)?.permissions())
}

/// Creates the log-like file `path` that a command appends to as it runs (checked already
/// as `target`): a device or FIFO is opened in place (never created, truncated or removed);
/// a new regular file is created with the umask's mode; under `force` an existing file is
/// replaced at once by a new empty file with the old one's mode (never truncated in place,
/// so a reader of the old file keeps its content). The flag says whether the file is new
/// (the caller may remove it again).
pub fn create_live(target: &Target) -> Result<(fs::File, bool)> {
    match target {
        Target::Stdout => Err(refused(
            target.path(),
            "standard output shows the session: give the log a file name",
        )),
        Target::InPlace(path) => fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map(|f| (f, false))
            .map_err(io_error(path)),
        Target::File {
            path,
            resolved,
            replace,
        } => {
            let name = resolved.file_name().expect("checked in Target::check");
            let mut staged = Staged::new_in(folder_of(resolved), name, path)?;
            staged.replace = *replace;
            staged.resolved = resolved.clone();
            let file = staged.file.as_ref().expect("a new staged file").as_file();
            if *replace {
                keep_mode(resolved, file).map_err(io_error(path))?;
            }
            let file = file.try_clone().map_err(io_error(path))?;
            staged.commit()?;
            Ok((file, true))
        }
    }
}

/// Temporary files of this process that exist now (removed by [`remove_temporaries`]).
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn live() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    // A panic elsewhere while the list was held leaves it valid: keep using it.
    LIVE.lock().unwrap_or_else(|p| p.into_inner())
}

/// Removes every temporary file this process is writing, then runs `then` with their number
/// (for a signal handler: clean up and exit) while still holding the list, so that no
/// temporary file can be renamed into place or made in between.
pub fn remove_temporaries_then(then: impl FnOnce(usize)) {
    let mut list = live();
    let removed = remove_listed(&mut list, |_| true);
    then(removed);
}

/// Removes the listed temporary files that `which` selects; returns how many it removed.
fn remove_listed(list: &mut Vec<PathBuf>, which: impl Fn(&Path) -> bool) -> usize {
    let mut removed = 0;
    list.retain(|p| {
        if !which(p) {
            return true;
        }
        removed += usize::from(fs::remove_file(p).is_ok());
        false
    });
    removed
}

/// An output's complete content in a temporary file beside it, waiting to be renamed into
/// place by [`Staged::commit`]; dropped uncommitted, the temporary file is removed.
#[derive(Debug)]
pub struct Staged {
    file: Option<tempfile::NamedTempFile>,
    temp: PathBuf,
    path: PathBuf,
    resolved: PathBuf,
    replace: bool,
}

impl Staged {
    fn new_in(dir: &Path, name: &std::ffi::OsStr, path: &Path) -> Result<Staged> {
        let mut prefix = OsString::from(".");
        prefix.push(name);
        prefix.push(".");
        // Registered under the lock, so a signal cannot come between creation and listing.
        let mut list = live();
        // 0666 less the umask, as the shell's `>` makes a file (tempfile's default is 0600).
        let file = tempfile::Builder::new()
            .prefix(&prefix)
            .suffix(TEMP_SUFFIX)
            .permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666))
            .tempfile_in(dir)
            .map_err(|error| {
                refused(
                    path,
                    &format!("cannot write into the folder {}: {error}", dir.display()),
                )
            })?;
        let temp = file.path().to_path_buf();
        list.push(temp.clone());
        Ok(Staged {
            file: Some(file),
            temp,
            path: path.to_path_buf(),
            resolved: dir.join(name),
            replace: false,
        })
    }

    /// The output as the user named it.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// True when the rename replaces an existing file (`--force`).
    pub fn replaces(&self) -> bool {
        self.replace
    }

    /// Renames the temporary file into place; without `force` this fails, leaving nothing,
    /// if the output appeared since it was checked.
    pub fn commit(mut self) -> Result<()> {
        let file = self.file.take().expect("committed once");
        let mut list = live();
        let result = if self.replace {
            file.persist(&self.resolved).map(|_| ())
        } else {
            file.persist_noclobber(&self.resolved).map(|_| ())
        };
        list.retain(|p| *p != self.temp);
        match result {
            Ok(()) => Ok(()),
            Err(e) if e.error.kind() == std::io::ErrorKind::AlreadyExists => {
                // Dropping e.file removes the temporary file.
                Err(Error::Exists(self.path.clone()))
            }
            Err(e) => Err(Error::Io {
                path: self.path.clone(),
                error: e.error,
            }),
        }
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if self.file.is_some() {
            live().retain(|p| *p != self.temp);
            // The NamedTempFile removes itself when dropped after this.
        }
    }
}

/// Writes `bytes` to `path` (`-`: standard output). Refuses when `path` exists unless `force`;
/// never leaves a half-written file at `path`.
pub fn write_new(path: &Path, bytes: &[u8], force: bool) -> Result<()> {
    Target::check(path, force, &[])?.write(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entries(dir: &Path) -> usize {
        fs::read_dir(dir).unwrap().count()
    }

    #[test]
    fn refuses_to_overwrite_unless_forced_and_leaves_no_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.json");
        write_new(&p, b"first", false).unwrap();
        assert!(matches!(
            write_new(&p, b"second", false),
            Err(Error::Exists(_))
        ));
        assert_eq!(fs::read(&p).unwrap(), b"first");
        write_new(&p, b"third", true).unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"third");
        assert_eq!(entries(dir.path()), 1);
    }

    #[test]
    fn a_file_that_appears_after_the_check_is_not_overwritten() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.json");
        let target = Target::check(&p, false, &[]).unwrap();
        let staged = target.stage(b"late").unwrap().unwrap();
        fs::write(&p, b"first").unwrap();
        assert!(matches!(staged.commit(), Err(Error::Exists(_))));
        assert_eq!(fs::read(&p).unwrap(), b"first");
        assert_eq!(entries(dir.path()), 1, "the temporary file is gone");
    }

    #[test]
    fn an_input_is_never_an_output_even_with_force() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("in.csv");
        fs::write(&p, b"ax,ay,az\n").unwrap();
        let link = dir.path().join("link.csv");
        std::os::unix::fs::symlink(&p, &link).unwrap();
        for out in [&p, &link] {
            let e = Target::check(out, true, &[&p]).unwrap_err().to_string();
            assert!(e.contains("is also the input"), "{e}");
        }
        assert_eq!(fs::read(&p).unwrap(), b"ax,ay,az\n");
    }

    #[test]
    fn missing_folders_and_folders_are_refused_before_any_work() {
        let dir = tempfile::tempdir().unwrap();
        let e = Target::check(&dir.path().join("no/x.json"), false, &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("cannot write into the folder"), "{e}");
        let e = Target::check(dir.path(), true, &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("is a folder"), "{e}");
        assert_eq!(
            Target::check(Path::new("-"), false, &[]).unwrap(),
            Target::Stdout
        );
    }

    #[test]
    fn forced_replacement_through_a_link_keeps_the_link() {
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real.json");
        fs::write(&real, b"old").unwrap();
        let link = dir.path().join("link.json");
        std::os::unix::fs::symlink(&real, &link).unwrap();
        write_new(&link, b"new", true).unwrap();
        assert!(
            fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(fs::read(&real).unwrap(), b"new");
    }

    #[test]
    fn temporaries_are_listed_while_staged_and_removed_on_request() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("big.csv");
        let staged = Target::check(&p, false, &[])
            .unwrap()
            .stage(b"rows")
            .unwrap()
            .unwrap();
        let temp = staged.temp.clone();
        let name = temp.file_name().unwrap().to_string_lossy().to_string();
        assert!(
            name.starts_with(".big.csv.") && name.ends_with(TEMP_SUFFIX),
            "{name}"
        );
        assert!(live().contains(&temp));
        // The signal handler's removal (without the exit, and of this test's file only).
        assert_eq!(remove_listed(&mut live(), |t| t == temp), 1);
        assert!(!temp.exists());
        assert!(staged.commit().is_err(), "nothing left to rename");
        assert!(!p.exists());
    }
}
