//! Where the run cache lives (`driver::kit` decides what is in it): one
//! file per key in a folder of the user's own.
//!
//! The folder is `$SCTC_CACHE_DIR`, else `$XDG_CACHE_HOME/sctc`, else
//! `~/.cache/sctc`, made with mode 0700 when missing. It is used only when
//! it is a real folder (not a link), owned by this user and writable by no
//! one else: an entry planted by another user would be flown as a
//! supervisor. Otherwise the command runs without the cache and says why.
//!
//! Entries are written to a temporary file in the folder and renamed over
//! the old entry, so a reader sees a whole entry or none and concurrent
//! runs never see each other's half-written files; entries are opened
//! without following links. Only files sctc names (`<64 hex digits>.kit`,
//! and its own stale temporary files) are ever removed, oldest first, when
//! the folder holds more than [`CACHE_BYTES`].

use std::fs;
use std::io::{Read, Write};
use std::os::unix::fs::{DirBuilderExt, MetadataExt, OpenOptionsExt, PermissionsExt};
use std::path::{Path, PathBuf};

/// The most the cache folder's entries may hold together.
pub const CACHE_BYTES: u64 = 2 << 30;

/// The run cache in a folder.
pub struct DirCache {
    dir: PathBuf,
    tool: String,
}

/// Why there is no cache, for a note (none when the user turned it off).
pub enum NoCache {
    Off,
    Refused(String),
}

impl DirCache {
    /// The cache of this user, or why there is none. `off`: `--no-cache`.
    pub fn open(off: bool) -> Result<DirCache, NoCache> {
        if off || std::env::var_os("SCTC_NO_CACHE").is_some_and(|v| !v.is_empty()) {
            return Err(NoCache::Off);
        }
        let dir = match std::env::var_os("SCTC_CACHE_DIR").filter(|v| !v.is_empty()) {
            Some(d) => PathBuf::from(d),
            None => match std::env::var_os("XDG_CACHE_HOME").filter(|v| !v.is_empty()) {
                Some(x) => PathBuf::from(x).join("sctc"),
                None => match std::env::var_os("HOME").filter(|v| !v.is_empty()) {
                    Some(h) => PathBuf::from(h).join(".cache").join("sctc"),
                    None => return Err(NoCache::Refused("no HOME to keep it in".into())),
                },
            },
        };
        let refuse = |why: String| NoCache::Refused(format!("{}: {why}", dir.display()));
        if !dir.exists() {
            fs::DirBuilder::new()
                .recursive(true)
                .mode(0o700)
                .create(&dir)
                .map_err(|e| refuse(format!("cannot make it ({e})")))?;
        }
        let meta = fs::symlink_metadata(&dir).map_err(|e| refuse(e.to_string()))?;
        if meta.file_type().is_symlink() {
            return Err(refuse("it is a link".into()));
        }
        if !meta.is_dir() {
            return Err(refuse("not a folder".into()));
        }
        // SAFETY: geteuid has no preconditions and cannot fail.
        let me = unsafe { libc::geteuid() };
        if meta.uid() != me {
            return Err(refuse("another user owns it".into()));
        }
        if meta.permissions().mode() & 0o022 != 0 {
            return Err(refuse("others may write in it".into()));
        }
        let tool = tool_identity()
            .ok_or_else(|| refuse("cannot tell this build of sctc from another".into()))?;
        Ok(DirCache { dir, tool })
    }

    fn entry(&self, key: &str) -> Option<PathBuf> {
        // Keys are hex digests; anything else never names a file.
        (key.len() == 64 && key.bytes().all(|b| b.is_ascii_hexdigit()))
            .then(|| self.dir.join(format!("{key}.kit")))
    }

    /// Removes the oldest entries while they hold more than
    /// [`CACHE_BYTES`], and temporary files older than a day (a run killed
    /// while storing).
    fn prune(&self) {
        let Ok(list) = fs::read_dir(&self.dir) else {
            return;
        };
        let mut entries = Vec::new();
        let mut total = 0u64;
        for e in list.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            let Ok(meta) = e.metadata() else { continue };
            if !meta.is_file() {
                continue;
            }
            let age = meta.modified().ok().and_then(|m| m.elapsed().ok());
            if name.starts_with(".sctc-kit") {
                if age.is_some_and(|a| a.as_secs() > 86_400) {
                    let _ = fs::remove_file(e.path());
                }
                continue;
            }
            if self
                .entry(name.strip_suffix(".kit").unwrap_or(""))
                .is_none()
            {
                continue;
            }
            total += meta.len();
            entries.push((meta.modified().ok(), meta.len(), e.path()));
        }
        entries.sort();
        for (_, len, path) in entries {
            if total <= CACHE_BYTES {
                break;
            }
            if fs::remove_file(&path).is_ok() {
                total -= len;
            }
        }
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }
}

impl sctc::driver::RunCache for DirCache {
    fn tool(&self) -> &str {
        &self.tool
    }

    fn load(&self, key: &str) -> Option<Vec<u8>> {
        let path = self.entry(key)?;
        let mut f = fs::OpenOptions::new()
            .read(true)
            .custom_flags(libc::O_NOFOLLOW)
            .open(path)
            .ok()?;
        let meta = f.metadata().ok()?;
        // SAFETY: as in `open`.
        if !meta.is_file() || meta.uid() != unsafe { libc::geteuid() } {
            return None;
        }
        let mut bytes = Vec::with_capacity(meta.len() as usize);
        f.read_to_end(&mut bytes).ok()?;
        Some(bytes)
    }

    fn store(&self, key: &str, bytes: &[u8]) {
        let Some(path) = self.entry(key) else { return };
        let Ok(mut tmp) = tempfile::Builder::new()
            .prefix(".sctc-kit")
            .tempfile_in(&self.dir)
        else {
            return;
        };
        if tmp.write_all(bytes).and_then(|_| tmp.flush()).is_err() {
            return;
        }
        // A failed rename leaves the old entry (or none); the temporary
        // file goes with `tmp`.
        let _ = tmp.persist(path);
        self.prune();
    }
}

/// sctc's version and this build of it: the binary's size, modification
/// time and inode, so that a rebuilt binary (a changed algorithm under the
/// same version number) never reads a kit an earlier build made.
fn tool_identity() -> Option<String> {
    let m = std::env::current_exe().and_then(fs::metadata).ok()?;
    Some(format!(
        "sctc {} {}-{}.{}-{}",
        env!("CARGO_PKG_VERSION"),
        m.len(),
        m.mtime(),
        m.mtime_nsec(),
        m.ino()
    ))
}
