//! The recording's file: written under a temporary sibling name and put in place (renamed over
//! the path) when the first message is written, so a run that fails to start leaves whatever
//! was at the path as it was; and locked, so a second recorder on the same path (another
//! thread, another process) is refused instead of interleaving its writes with the first's.
//!
//! The lock is an advisory `flock` held on every inode the path names while the recorder
//! runs: the file that was there before (or an empty placeholder when there was none), and the
//! new file. A recorder that locks an inode checks that the path still names it, so a rename
//! or removal between its open and its lock cannot let two recorders through.

use super::RecordError;
use rustix::fs::{flock, FlockOperation};
use std::fs::{File, OpenOptions};
use std::io::{Seek, SeekFrom, Write};
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// Where a recording goes and what it holds until then.
#[derive(Debug)]
pub(crate) struct Target {
    path: PathBuf,
    temp: PathBuf,
    /// The inode the path named at the start, locked until the end.
    _guard: File,
    /// The path held no file: the guard is an empty placeholder of this recorder's own.
    placeholder: bool,
    /// The file being written (a second handle, to sync it).
    file: File,
    committed: bool,
}

fn create_error(path: &Path, source: std::io::Error) -> RecordError {
    RecordError::Create {
        path: path.to_path_buf(),
        source,
    }
}

/// Lock `file` without waiting; `Ok(false)` when another holds it.
fn try_lock(file: &File) -> std::io::Result<bool> {
    match flock(file, FlockOperation::NonBlockingLockExclusive) {
        Ok(()) => Ok(true),
        Err(e) if e == rustix::io::Errno::WOULDBLOCK => Ok(false),
        Err(e) => Err(e.into()),
    }
}

/// Does `path` still name the inode of `file`?
fn names(path: &Path, file: &File) -> std::io::Result<bool> {
    let held = file.metadata()?;
    Ok(match std::fs::metadata(path) {
        Ok(now) => now.dev() == held.dev() && now.ino() == held.ino(),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => false,
        Err(e) => return Err(e),
    })
}

/// The temporary sibling of `path` for this recorder (unique within the process and across
/// processes).
fn temp_name(path: &Path) -> PathBuf {
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let name = path
        .file_name()
        .map_or_else(|| "recording".into(), |n| n.to_string_lossy().into_owned());
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    path.with_file_name(format!(".{name}.{}-{n}.partial", std::process::id()))
}

impl Target {
    /// Lock `path` (creating an empty placeholder when nothing is there) and create its
    /// temporary sibling, locked as well; the file to write is the sibling.
    pub(crate) fn open(path: &Path) -> Result<(Self, File), RecordError> {
        let err = |e| create_error(path, e);
        let (guard, placeholder) = loop {
            let (file, created) = match OpenOptions::new().write(true).create_new(true).open(path) {
                Ok(f) => (f, true),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    // Opened for reading only: nothing is written to the old file.
                    (File::open(path).map_err(err)?, false)
                }
                Err(e) => return Err(err(e)),
            };
            if !file.metadata().map_err(err)?.is_file() {
                return Err(err(std::io::Error::new(
                    std::io::ErrorKind::InvalidInput,
                    "not a regular file",
                )));
            }
            if !try_lock(&file).map_err(err)? {
                return Err(RecordError::Busy {
                    path: path.to_path_buf(),
                });
            }
            if names(path, &file).map_err(err)? {
                break (file, created);
            }
            // Renamed or removed between the open and the lock: take the path's file again.
        };
        let temp = temp_name(path);
        let opened = OpenOptions::new()
            .read(true)
            .write(true)
            .create_new(true)
            .open(&temp)
            .and_then(|file| {
                let second = file.try_clone()?;
                Ok((file, second))
            });
        let (file, second) = match opened {
            Ok(f) => f,
            Err(e) => {
                if placeholder {
                    let _ = std::fs::remove_file(path);
                }
                return Err(err(e));
            }
        };
        // From here on, dropping the target cleans up.
        let target = Self {
            path: path.to_path_buf(),
            temp,
            _guard: guard,
            placeholder,
            file: second,
            committed: false,
        };
        // Locked before it takes the path's place: a recorder opening the path afterwards
        // finds it held.
        if !try_lock(&file).map_err(err)? {
            return Err(RecordError::Busy {
                path: path.to_path_buf(),
            });
        }
        Ok((target, file))
    }

    /// Wait until the file's data is on the device.
    pub(crate) fn sync(&self) -> std::io::Result<()> {
        self.file.sync_data()
    }

    /// Put the recording in the path's place (once).
    pub(crate) fn commit(&mut self) -> Result<(), RecordError> {
        if !self.committed {
            std::fs::rename(&self.temp, &self.path).map_err(|e| {
                RecordError::Write(format!(
                    "cannot rename {} to {}: {e}",
                    self.temp.display(),
                    self.path.display()
                ))
            })?;
            self.committed = true;
        }
        Ok(())
    }
}

impl Drop for Target {
    fn drop(&mut self) {
        // Never put in place: the path keeps what it had, and nothing of this recorder stays.
        if !self.committed {
            let _ = std::fs::remove_file(&self.temp);
            if self.placeholder {
                let _ = std::fs::remove_file(&self.path);
            }
        }
    }
}

/// A writer that counts the bytes its inner writer accepted (the file's length so far: the
/// MCAP writer seeks back only to patch what it wrote), for the account of a failed write.
#[derive(Debug)]
pub(crate) struct Counted<W> {
    inner: W,
    pos: u64,
    end: Arc<AtomicU64>,
}

impl<W> Counted<W> {
    /// Count what `inner` accepts into `end`.
    pub(crate) fn new(inner: W, end: Arc<AtomicU64>) -> Self {
        Self { inner, pos: 0, end }
    }
}

impl<W: Write> Write for Counted<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.pos += n as u64;
        self.end.fetch_max(self.pos, Ordering::Release);
        Ok(n)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

impl<W: Seek> Seek for Counted<W> {
    fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
        self.pos = self.inner.seek(pos)?;
        Ok(self.pos)
    }
}
