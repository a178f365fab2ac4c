//! Output writing of the `sctc` binary (the library never writes files),
//! under one contract: sctc never loses a user's data.
//!
//! - A single output file (`-o sup.gen`) is written to a fresh temporary
//!   file in the target's folder — created exclusively, with an
//!   unpredictable name, never through a symbolic link (the `tempfile`
//!   crate) — and renamed over the target, so the target is either the old
//!   file or the complete new one.
//! - An output folder (`build -o DIR`, `simulate -o DIR`) may hold the
//!   user's own files. sctc keeps a manifest of the files it wrote in
//!   `DIR/.sctc/manifest` and only ever replaces or removes files listed
//!   there; a new output whose path is taken by anything else (a user's
//!   file, folder or link) is refused before anything is touched.
//! - The manifest is untrusted input: a folder may come from someone
//!   else's archive or repository. Only plain relative names (no `..`,
//!   `.`, empty or absolute parts, nothing inside `.sctc`) whose folders on
//!   the way are real folders, never links, are replaced or removed; any
//!   other line is refused with the manifest's `file:line` before anything
//!   is touched, and so is a manifest that is not a regular file.
//! - A folder gets all of a build or none of it: the new files are staged
//!   in `DIR/.sctc/staging-*` and renamed into place one by one, the
//!   replaced ones kept aside until every rename has succeeded; a failure
//!   puts everything back.
//! - `DIR/.sctc/lock` is held (an OS file lock, released by the kernel when
//!   the process dies) while a folder is written, so concurrent writers into
//!   one folder take turns and the folder always holds one complete output.
//!   Under the lock, staging left by a killed process is removed.

use std::collections::{BTreeMap, BTreeSet};
use std::fs::File;
use std::io::Write as _;
use std::path::{Component, Path, PathBuf};

/// The files of one output folder, by `/`-separated path relative to it.
pub type Files = BTreeMap<String, Vec<u8>>;

/// The bookkeeping folder sctc keeps inside every output folder.
pub const META: &str = ".sctc";
const MANIFEST: &str = "manifest";
const LOCK: &str = "lock";
const STAGING_PREFIX: &str = "staging-";
const MANIFEST_HEADER: &str =
    "# Files written by sctc into this folder, one per line. sctc replaces or removes only these.";

/// Why an output was not written, and what state the disk is in.
#[derive(Debug)]
pub enum OutputError {
    /// Refused before anything was touched.
    Refused { path: PathBuf, reason: String },
    /// A line of `DIR/.sctc/manifest` that names something sctc must not
    /// replace or remove (outside the folder, or through a link); refused
    /// before anything was touched.
    BadManifest {
        manifest: PathBuf,
        line: usize,
        entry: String,
        reason: &'static str,
    },
    /// An I/O error; `restored` says whether every output folder was put
    /// back as it was (false only if the rollback itself failed).
    Io {
        path: PathBuf,
        error: std::io::Error,
        restored: bool,
    },
}

impl OutputError {
    /// The path the error is about.
    pub fn path(&self) -> &Path {
        match self {
            OutputError::Refused { path, .. } | OutputError::Io { path, .. } => path,
            OutputError::BadManifest { manifest, .. } => manifest,
        }
    }

    /// Whether the outputs are exactly as they were before the attempt.
    pub fn nothing_written(&self) -> bool {
        match self {
            OutputError::Refused { .. } | OutputError::BadManifest { .. } => true,
            OutputError::Io { restored, .. } => *restored,
        }
    }
}

impl std::fmt::Display for OutputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OutputError::Refused { path, reason } => write!(f, "`{}` {reason}", path.display()),
            OutputError::Io { path, error, .. } => {
                write!(f, "cannot write `{}`: {error}", path.display())
            }
            OutputError::BadManifest {
                manifest,
                line,
                entry,
                reason,
            } => write!(
                f,
                "{}:{line}: the manifest lists `{entry}`, {reason}; sctc replaces or removes only plain names inside the output folder, so it refuses this folder (remove the line, or the folder's `.sctc` if sctc did not make it)",
                manifest.display()
            ),
        }
    }
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |error| OutputError::Io {
        path: path.to_path_buf(),
        error,
        restored: true,
    }
}

/// Writes `bytes` to `path` through a fresh temporary file in its folder
/// (exclusive, unpredictable name, no link followed) renamed into place.
/// An existing folder at `path` is refused; an existing file is replaced.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_file_with(path, |w| w.write_all(bytes))
}

/// [`write_file`] of what `write` writes, handed to the temporary file as
/// it is made (a product's `.gen` text need not be held in memory whole).
pub fn write_file_with(
    path: &Path,
    write: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>,
) -> Result<(), OutputError> {
    if std::fs::symlink_metadata(path).is_ok_and(|m| m.is_dir()) {
        return Err(OutputError::Refused {
            path: path.to_path_buf(),
            reason: "is a folder, not a file".into(),
        });
    }
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    // The file gets the permissions a plain create would give (0666 less
    // the umask), or those of the file it replaces; tempfile's default,
    // 0600, would hide the output from the user's group.
    use std::os::unix::fs::PermissionsExt as _;
    let permissions = std::fs::metadata(path)
        .ok()
        .filter(|m| m.is_file())
        .map(|m| m.permissions())
        .unwrap_or_else(|| std::fs::Permissions::from_mode(0o666));
    let mut tmp = tempfile::Builder::new()
        .prefix(".sctc-")
        .suffix(".tmp")
        .permissions(permissions)
        .tempfile_in(parent)
        .map_err(io_err(path))?;
    {
        let mut buffered = std::io::BufWriter::new(tmp.as_file_mut());
        write(&mut buffered)
            .and_then(|()| buffered.flush())
            .map_err(io_err(path))?;
    }
    // On failure the temporary file is removed when `e.file` drops.
    tmp.persist(path).map_err(|e| OutputError::Io {
        path: path.to_path_buf(),
        error: e.error,
        restored: true,
    })?;
    Ok(())
}

/// One output folder under way: its lock, staging and the plan.
struct Folder {
    dir: PathBuf,
    /// The folders sctc created for it (innermost last), removed again if
    /// the write fails.
    created: Vec<PathBuf>,
    /// Whether sctc created `DIR/.sctc` for this write.
    meta_created: bool,
    _lock: File,
    staging: tempfile::TempDir,
    old_manifest: BTreeSet<String>,
    new_manifest: BTreeSet<String>,
}

/// A rename done during the commit, undone on failure.
enum Done {
    /// `DIR/rel` was moved aside to `staging/old/rel`.
    MovedAside { rel: String },
    /// The new `DIR/rel` was moved in from `staging/new/rel`.
    MovedIn { rel: String },
    /// A sub-folder sctc created in `DIR`.
    CreatedDir { path: PathBuf },
}

/// Writes each folder's files, all of them or none: see the module
/// documentation for the contract.
pub fn write_folders(outputs: &[(&Path, &Files)]) -> Result<(), OutputError> {
    // Refuse what cannot work before touching anything.
    for (dir, files) in outputs {
        preflight(dir, files)?;
    }
    // Lock the folders in one order, so that two writers of overlapping
    // sets cannot deadlock.
    let mut order: Vec<usize> = (0..outputs.len()).collect();
    order.sort_by(|&a, &b| outputs[a].0.cmp(outputs[b].0));
    let mut folders: Vec<Folder> = Vec::new();
    let fail = |folders: &mut Vec<Folder>, e: OutputError| -> OutputError {
        let mut restored = e.nothing_written();
        for f in folders.drain(..).rev() {
            restored &= abandon(f);
        }
        with_restored(e, restored)
    };
    for &k in &order {
        let (dir, files) = outputs[k];
        match prepare(dir, files) {
            Ok(f) => folders.push(f),
            Err(e) => return Err(fail(&mut folders, e)),
        }
    }
    // Commit every folder; on a failure undo them all.
    let mut done: Vec<Vec<Done>> = Vec::new();
    for f in &folders {
        let mut log = Vec::new();
        let result = commit(f, &mut log);
        done.push(log);
        if let Err(e) = result {
            let mut restored = true;
            for (f, log) in folders.iter().zip(done.iter_mut()).rev() {
                restored &= rollback(f, log);
            }
            return Err(fail(&mut folders, with_restored(e, restored)));
        }
    }
    // Every folder holds its new output: record it and drop the old files.
    for f in folders {
        finish(f)?;
    }
    Ok(())
}

fn with_restored(e: OutputError, restored: bool) -> OutputError {
    match e {
        OutputError::Io { path, error, .. } => OutputError::Io {
            path,
            error,
            restored,
        },
        r => r,
    }
}

/// Checks that `dir` can be an output folder and that every relative path
/// is a plain one, without touching the disk.
fn preflight(dir: &Path, files: &Files) -> Result<(), OutputError> {
    let refuse = |reason: &str| OutputError::Refused {
        path: dir.to_path_buf(),
        reason: reason.to_string(),
    };
    if let Ok(m) = std::fs::metadata(dir)
        && !m.is_dir()
    {
        return Err(refuse(
            "exists and is not a folder; choose another output folder",
        ));
    }
    // An existing ancestor that is a file makes create_dir_all fail; say so
    // before anything else is created.
    for a in dir.ancestors().skip(1) {
        if a.as_os_str().is_empty() {
            break;
        }
        if let Ok(m) = std::fs::metadata(a) {
            if !m.is_dir() {
                return Err(OutputError::Refused {
                    path: a.to_path_buf(),
                    reason: "is not a folder, so it cannot hold the output folder".into(),
                });
            }
            break;
        }
    }
    for rel in files.keys() {
        if plain_name(rel).is_err() {
            return Err(refuse(&format!("cannot hold the output `{rel}`")));
        }
    }
    Ok(())
}

/// Ok when `rel` is a plain relative name inside an output folder: parts
/// separated by single `/`, none empty, `.` or `..`, the first not
/// [`META`], no line break or NUL; otherwise why not. Resolving such a
/// name without following links cannot leave the folder.
fn plain_name(rel: &str) -> Result<(), &'static str> {
    if rel.is_empty() {
        return Err("an empty name");
    }
    if rel.starts_with('/') {
        return Err("an absolute path");
    }
    if rel.contains(['\n', '\r', '\0']) {
        return Err("a name with a control character");
    }
    let mut parts = rel.split('/').peekable();
    if parts.peek() == Some(&META) {
        return Err("a path inside sctc's bookkeeping folder `.sctc`");
    }
    for part in parts {
        match part {
            "" => return Err("a path with an empty part (`//` or a trailing `/`)"),
            "." => return Err("a path with a `.` part"),
            ".." => return Err("a path with a `..` part, which leads out of the folder"),
            _ => {}
        }
    }
    // `Path` must see the same parts (it would drop nothing here).
    debug_assert!(
        Path::new(rel)
            .components()
            .all(|c| matches!(c, Component::Normal(_)))
    );
    Ok(())
}

/// Creates the folder if needed, takes its lock, clears stale staging,
/// checks every output path against the manifest and stages the files.
fn prepare(dir: &Path, files: &Files) -> Result<Folder, OutputError> {
    let mut created = Vec::new();
    let mut missing: Vec<&Path> = dir
        .ancestors()
        .take_while(|a| !a.as_os_str().is_empty() && std::fs::symlink_metadata(a).is_err())
        .collect();
    missing.reverse();
    for m in missing {
        match std::fs::create_dir(m) {
            Ok(()) => created.push(m.to_path_buf()),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
            Err(e) => {
                remove_created(&created);
                return Err(io_err(m)(e));
            }
        }
    }
    let meta = dir.join(META);
    let mut meta_created = false;
    let result = (|| {
        match std::fs::create_dir(&meta) {
            Ok(()) => meta_created = true,
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
            Err(e) => return Err(io_err(&meta)(e)),
        }
        if !std::fs::symlink_metadata(&meta).is_ok_and(|m| m.is_dir()) {
            return Err(OutputError::Refused {
                path: meta.clone(),
                reason: "is not the folder sctc keeps its bookkeeping in".into(),
            });
        }
        let lock = take_lock(&meta)?;
        // The manifest is checked before anything, even stale staging, is
        // touched: it decides what may be removed.
        let old_manifest = read_manifest(dir, &meta.join(MANIFEST))?;
        remove_stale_staging(&meta);
        let new_manifest: BTreeSet<String> = files.keys().cloned().collect();
        for rel in &new_manifest {
            check_writable(dir, rel, &old_manifest)?;
        }
        let staging = tempfile::Builder::new()
            .prefix(STAGING_PREFIX)
            .tempdir_in(&meta)
            .map_err(io_err(&meta))?;
        for (rel, bytes) in files {
            let p = staging.path().join("new").join(rel);
            if let Some(d) = p.parent() {
                std::fs::create_dir_all(d).map_err(io_err(dir))?;
            }
            std::fs::write(&p, bytes).map_err(io_err(&dir.join(rel)))?;
        }
        Ok(Folder {
            dir: dir.to_path_buf(),
            created: Vec::new(),
            meta_created: false,
            _lock: lock,
            staging,
            old_manifest,
            new_manifest,
        })
    })();
    match result {
        Ok(mut f) => {
            f.created = created;
            f.meta_created = meta_created;
            Ok(f)
        }
        Err(e) => {
            // Leave no trace of a refused or failed write in a folder that
            // had no bookkeeping before.
            if meta_created {
                let _ = std::fs::remove_dir_all(&meta);
            }
            remove_created(&created);
            Err(e)
        }
    }
}

/// Takes `meta/lock`, waiting while another sctc holds it. A writer that
/// gave up may have removed the folder between our open and our lock, so
/// the lock counts only if the path still names the file we locked.
fn take_lock(meta: &Path) -> Result<File, OutputError> {
    use std::os::unix::fs::MetadataExt as _;
    let path = meta.join(LOCK);
    loop {
        if let Err(e) = std::fs::create_dir(meta)
            && e.kind() != std::io::ErrorKind::AlreadyExists
        {
            return Err(io_err(meta)(e));
        }
        let lock = File::options()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .map_err(io_err(&path))?;
        lock.lock().map_err(io_err(&path))?;
        let held = lock.metadata().map_err(io_err(&path))?;
        if std::fs::metadata(&path).is_ok_and(|m| m.ino() == held.ino() && m.dev() == held.dev()) {
            return Ok(lock);
        }
    }
}

/// Removes folders sctc created, innermost first, only while empty.
fn remove_created(created: &[PathBuf]) -> bool {
    let mut ok = true;
    for d in created.iter().rev() {
        ok &= std::fs::remove_dir(d).is_ok();
    }
    ok
}

/// Undoes `prepare`: drops the staging and the folders sctc created.
fn abandon(f: Folder) -> bool {
    let Folder {
        dir,
        created,
        meta_created,
        _lock,
        staging,
        ..
    } = f;
    drop(staging);
    if !meta_created {
        return true;
    }
    let meta_gone = std::fs::remove_dir_all(dir.join(META)).is_ok();
    drop(_lock);
    meta_gone & remove_created(&created)
}

/// Staging folders in `meta` belong to a writer that died: we hold the lock.
fn remove_stale_staging(meta: &Path) {
    let Ok(entries) = std::fs::read_dir(meta) else {
        return;
    };
    for e in entries.flatten() {
        if e.file_name().to_string_lossy().starts_with(STAGING_PREFIX) {
            let _ = std::fs::remove_dir_all(e.path());
        }
    }
}

/// Reads the manifest of the output folder `dir` at `path`, refusing (with
/// its line) every entry sctc must not replace or remove: a name that is
/// not plain ([`plain_name`]), or one whose folders on the way include a
/// symbolic link or something that is not a folder sctc could have made.
/// A manifest that is itself a link or not a regular file is refused.
fn read_manifest(dir: &Path, path: &Path) -> Result<BTreeSet<String>, OutputError> {
    match std::fs::symlink_metadata(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(BTreeSet::new()),
        Err(e) => return Err(io_err(path)(e)),
        Ok(m) if !m.is_file() => {
            return Err(OutputError::Refused {
                path: path.to_path_buf(),
                reason: "is not a regular file (a link or a folder), so it is not a manifest sctc wrote; remove it or choose another output folder (nothing was written)".into(),
            });
        }
        Ok(_) => {}
    }
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    let mut entries = BTreeSet::new();
    for (k, line) in text.lines().enumerate() {
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = |reason| OutputError::BadManifest {
            manifest: path.to_path_buf(),
            line: k + 1,
            entry: line.to_string(),
            reason,
        };
        plain_name(line).map_err(bad)?;
        // Every folder on the way must be a real folder (or absent, then
        // the entry names nothing): a planted link `up -> ..` would
        // otherwise make `up/x` name a file outside the folder.
        let mut p = dir.to_path_buf();
        let parts: Vec<&str> = line.split('/').collect();
        for part in &parts[..parts.len() - 1] {
            p.push(part);
            match std::fs::symlink_metadata(&p) {
                Err(_) => break,
                Ok(m) if m.file_type().is_symlink() => {
                    return Err(bad("a path through a symbolic link"));
                }
                Ok(m) if !m.is_dir() => break,
                Ok(_) => {}
            }
        }
        entries.insert(line.to_string());
    }
    Ok(entries)
}

fn write_manifest(meta: &Path, entries: &BTreeSet<String>) -> Result<(), OutputError> {
    let mut text = String::from(MANIFEST_HEADER);
    text.push('\n');
    for e in entries {
        text.push_str(e);
        text.push('\n');
    }
    write_file(&meta.join(MANIFEST), text.as_bytes())
}

/// `DIR/rel` may be written when nothing is there, or when it is a file
/// (or link) sctc wrote; every folder on the way must be a real folder.
fn check_writable(dir: &Path, rel: &str, manifest: &BTreeSet<String>) -> Result<(), OutputError> {
    let mut p = dir.to_path_buf();
    let parts: Vec<&str> = rel.split('/').collect();
    for (k, part) in parts.iter().enumerate() {
        p.push(part);
        let Ok(m) = std::fs::symlink_metadata(&p) else {
            return Ok(());
        };
        let last = k + 1 == parts.len();
        if !last && !m.is_dir() {
            return Err(OutputError::Refused {
                path: p,
                reason: format!(
                    "is in the way of the output `{rel}` and was not written by sctc; nothing was written"
                ),
            });
        }
        if last && (m.is_dir() || !manifest.contains(rel)) {
            return Err(OutputError::Refused {
                path: p,
                reason: "exists and was not written by sctc; move it away or choose another output folder (nothing was written). sctc replaces only the files listed in the folder's `.sctc/manifest`; an output folder from an sctc older than that record has none, so remove it once".into(),
            });
        }
    }
    Ok(())
}

/// Moves every new file into place, the files it replaces and the old
/// outputs it no longer has aside; `log` records each step for rollback.
fn commit(f: &Folder, log: &mut Vec<Done>) -> Result<(), OutputError> {
    // Whatever happens next, the manifest must cover both sets, so that a
    // crash half-way leaves no file of sctc's unlisted.
    let union: BTreeSet<String> = f.old_manifest.union(&f.new_manifest).cloned().collect();
    write_manifest(&f.dir.join(META), &union)?;
    let new = f.staging.path().join("new");
    let old = f.staging.path().join("old");
    let gone: Vec<&String> = f.old_manifest.difference(&f.new_manifest).collect();
    for rel in f.new_manifest.iter().chain(gone.iter().copied()) {
        let target = f.dir.join(rel);
        let err = io_err(&target);
        let present = std::fs::symlink_metadata(&target);
        // An old output the user replaced by a folder is theirs now.
        if !f.new_manifest.contains(rel) && present.as_ref().is_ok_and(|m| m.is_dir()) {
            continue;
        }
        if present.is_ok() {
            let aside = old.join(rel);
            if let Some(d) = aside.parent() {
                std::fs::create_dir_all(d).map_err(io_err(&target))?;
            }
            std::fs::rename(&target, &aside).map_err(io_err(&target))?;
            log.push(Done::MovedAside { rel: rel.clone() });
        }
        if !f.new_manifest.contains(rel) {
            continue;
        }
        if let Some(parent) = target.parent() {
            let mut missing: Vec<&Path> = parent
                .ancestors()
                .take_while(|a| *a != f.dir && std::fs::symlink_metadata(a).is_err())
                .collect();
            missing.reverse();
            for m in missing {
                std::fs::create_dir(m).map_err(io_err(m))?;
                log.push(Done::CreatedDir {
                    path: m.to_path_buf(),
                });
            }
        }
        std::fs::rename(new.join(rel), &target).map_err(err)?;
        log.push(Done::MovedIn { rel: rel.clone() });
    }
    Ok(())
}

/// Undoes a commit's steps in reverse and restores the old manifest;
/// true when everything was put back.
fn rollback(f: &Folder, log: &mut Vec<Done>) -> bool {
    let mut ok = true;
    let new = f.staging.path().join("new");
    let old = f.staging.path().join("old");
    while let Some(step) = log.pop() {
        ok &= match step {
            Done::MovedIn { rel } => std::fs::rename(f.dir.join(&rel), new.join(&rel)).is_ok(),
            Done::MovedAside { rel } => std::fs::rename(old.join(&rel), f.dir.join(&rel)).is_ok(),
            Done::CreatedDir { path } => std::fs::remove_dir(path).is_ok(),
        };
    }
    ok & write_manifest(&f.dir.join(META), &f.old_manifest).is_ok()
}

/// Records the new manifest, drops the staging (with the replaced files)
/// and the sub-folders the removed outputs leave empty.
fn finish(f: Folder) -> Result<(), OutputError> {
    write_manifest(&f.dir.join(META), &f.new_manifest).map_err(|e| with_restored(e, false))?;
    for rel in f.old_manifest.difference(&f.new_manifest) {
        let mut p = f.dir.join(rel);
        while p.pop() && p != f.dir {
            if std::fs::remove_dir(&p).is_err() {
                break;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("sctc-output-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn files(pairs: &[(&str, &str)]) -> Files {
        pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.as_bytes().to_vec()))
            .collect()
    }

    fn listing(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn writes_several_folders_and_replaces_only_its_own_files() {
        let d = scratch("several");
        let (a, b) = (d.join("x/a"), d.join("x/b"));
        let first = files(&[("1.txt", "one"), ("sub/gone.txt", "g")]);
        write_folders(&[(&a, &first)]).unwrap();
        std::fs::write(a.join("mine.txt"), "the user's").unwrap();
        let (fa, fb) = (files(&[("1.txt", "uno")]), files(&[("sub/2.txt", "two")]));
        write_folders(&[(&a, &fa), (&b, &fb)]).unwrap();
        // sctc's old output is replaced or removed, the user's file stays.
        assert_eq!(listing(&a), [".sctc", "1.txt", "mine.txt"]);
        assert_eq!(std::fs::read_to_string(a.join("1.txt")).unwrap(), "uno");
        assert_eq!(std::fs::read_to_string(b.join("sub/2.txt")).unwrap(), "two");
        assert_eq!(listing(&d.join("x")), ["a", "b"]);
        assert_eq!(listing(&a.join(".sctc")), ["lock", "manifest"]);
    }

    #[test]
    fn a_users_file_in_the_way_is_refused_and_nothing_changes() {
        let d = scratch("user-file");
        let a = d.join("a");
        write_folders(&[(&a, &files(&[("1.txt", "one")]))]).unwrap();
        std::fs::write(a.join("2.txt"), "the user's").unwrap();
        let e = write_folders(&[(&a, &files(&[("1.txt", "uno"), ("2.txt", "two")]))]).unwrap_err();
        assert!(matches!(e, OutputError::Refused { .. }), "{e}");
        assert!(
            e.to_string()
                .contains("2.txt` exists and was not written by sctc"),
            "{e}"
        );
        assert_eq!(std::fs::read_to_string(a.join("1.txt")).unwrap(), "one");
        assert_eq!(
            std::fs::read_to_string(a.join("2.txt")).unwrap(),
            "the user's"
        );
    }

    #[test]
    fn a_failure_leaves_every_folder_as_it_was() {
        let d = scratch("failure");
        let a = d.join("a");
        write_folders(&[(&a, &files(&[("keep.txt", "old")]))]).unwrap();
        // The second folder's parent is a file, so it is refused up front.
        std::fs::write(d.join("blocker"), "").unwrap();
        let bad = d.join("blocker/b");
        let f = files(&[("keep.txt", "new")]);
        let e = write_folders(&[(&a, &f), (&bad, &f)]).unwrap_err();
        assert!(e.nothing_written());
        assert_eq!(std::fs::read_to_string(a.join("keep.txt")).unwrap(), "old");
        assert_eq!(listing(&d), ["a", "blocker"]);
        // A failure during the commit (a staged file vanished) is rolled back.
        let (x, y) = (d.join("x"), d.join("y"));
        let (fx, fy) = (files(&[("1", "x1")]), files(&[("1", "y1"), ("2", "y2")]));
        write_folders(&[(&x, &fx), (&y, &fy)]).unwrap();
        let mut log = Vec::new();
        let fx2 = files(&[("1", "x2")]);
        let fy2 = files(&[("1", "y2"), ("3", "y3")]);
        let px = prepare(&x, &fx2).unwrap();
        let py = prepare(&y, &fy2).unwrap();
        std::fs::remove_file(py.staging.path().join("new/3")).unwrap();
        commit(&px, &mut log).unwrap();
        let mut log_y = Vec::new();
        assert!(commit(&py, &mut log_y).is_err());
        assert!(rollback(&py, &mut log_y) && rollback(&px, &mut log));
        drop((px, py));
        assert_eq!(std::fs::read_to_string(x.join("1")).unwrap(), "x1");
        assert_eq!(std::fs::read_to_string(y.join("1")).unwrap(), "y1");
        assert_eq!(std::fs::read_to_string(y.join("2")).unwrap(), "y2");
        assert_eq!(listing(&y), [".sctc", "1", "2"]);
        assert_eq!(
            read_manifest(&y, &y.join(".sctc/manifest")).unwrap(),
            ["1".to_string(), "2".to_string()].into()
        );
    }

    #[test]
    fn a_file_at_the_folder_path_is_refused_untouched() {
        let d = scratch("file-at-dir");
        let p = d.join("report");
        std::fs::write(&p, "the user's").unwrap();
        let e = write_folders(&[(&p, &files(&[("1", "x")]))]).unwrap_err();
        assert!(e.nothing_written(), "{e}");
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "the user's");
        assert_eq!(listing(&d), ["report"]);
    }

    /// A manifest planted in a folder (copied from someone else's archive)
    /// names files outside it: each form is refused with its line, before
    /// anything is touched, and the file it names survives.
    #[test]
    fn a_planted_manifest_never_reaches_outside_the_folder() {
        let d = scratch("planted");
        let out = d.join("a/out");
        for (entry, link) in [
            ("../x", false),
            ("../../x", false),
            ("d/../../x", false),
            ("./../x", false),
            ("/etc/passwd", false),
            (".sctc/lock", false),
            ("a//b", false),
            ("up/x", true),
        ] {
            let _ = std::fs::remove_dir_all(d.join("a"));
            std::fs::create_dir_all(out.join(".sctc")).unwrap();
            std::fs::write(d.join("a/x"), "precious").unwrap();
            std::fs::write(d.join("x"), "precious").unwrap();
            if link {
                std::os::unix::fs::symlink("..", out.join("up")).unwrap();
            }
            let manifest = format!("{MANIFEST_HEADER}\nold.txt\n{entry}\n");
            std::fs::write(out.join(".sctc/manifest"), &manifest).unwrap();
            std::fs::write(out.join("old.txt"), "an old output").unwrap();
            let e = write_folders(&[(&out, &files(&[("1.txt", "one")]))]).unwrap_err();
            assert!(e.nothing_written(), "{entry}: {e}");
            assert!(
                e.to_string()
                    .contains(".sctc/manifest:3: the manifest lists"),
                "{entry}: {e}"
            );
            assert_eq!(std::fs::read_to_string(d.join("a/x")).unwrap(), "precious");
            assert_eq!(std::fs::read_to_string(d.join("x")).unwrap(), "precious");
            // Nothing in the folder was touched either.
            assert_eq!(
                std::fs::read_to_string(out.join("old.txt")).unwrap(),
                "an old output"
            );
            assert!(!out.join("1.txt").exists(), "{entry}");
            assert_eq!(
                std::fs::read_to_string(out.join(".sctc/manifest")).unwrap(),
                manifest
            );
        }
        // A manifest that is a link is refused too (and its target kept).
        let _ = std::fs::remove_dir_all(d.join("a"));
        std::fs::create_dir_all(out.join(".sctc")).unwrap();
        std::fs::write(d.join("list"), "x\n").unwrap();
        std::os::unix::fs::symlink(d.join("list"), out.join(".sctc/manifest")).unwrap();
        let e = write_folders(&[(&out, &files(&[("1.txt", "one")]))]).unwrap_err();
        assert!(e.to_string().contains("is not a regular file"), "{e}");
        assert_eq!(std::fs::read_to_string(d.join("list")).unwrap(), "x\n");
    }

    #[test]
    fn stale_staging_is_removed() {
        let d = scratch("stale");
        let a = d.join("a");
        write_folders(&[(&a, &files(&[("1", "x")]))]).unwrap();
        std::fs::create_dir_all(a.join(".sctc/staging-dead/new")).unwrap();
        std::fs::write(a.join(".sctc/staging-dead/new/1"), "half").unwrap();
        write_folders(&[(&a, &files(&[("1", "y")]))]).unwrap();
        assert_eq!(listing(&a.join(".sctc")), ["lock", "manifest"]);
    }

    #[test]
    fn write_file_replaces_a_planted_link_not_its_target() {
        let d = scratch("link");
        let victim = d.join("victim");
        std::fs::write(&victim, "precious").unwrap();
        let out = d.join("sup.gen");
        std::os::unix::fs::symlink(&victim, &out).unwrap();
        write_file(&out, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
        // Permissions as a plain create gives them, not tempfile's 0600.
        use std::os::unix::fs::PermissionsExt as _;
        let plain = d.join("plain");
        std::fs::write(&plain, "").unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&out), mode(&plain));
        // A replaced file keeps its permissions.
        std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o640)).unwrap();
        write_file(&out, b"newer").unwrap();
        assert_eq!(mode(&out), 0o640);
        std::fs::remove_file(&plain).unwrap();
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "newer");
        assert_eq!(listing(&d), ["sup.gen", "victim"]);
    }
}
