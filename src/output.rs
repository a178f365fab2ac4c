//! File writing of the `sctc` binary (declared by `main.rs`, not part of
//! the library, which never writes files): every command writes all of
//! its outputs or none, so a failure never leaves a half-written folder or
//! a truncated file behind.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Writes `bytes` to a temporary file beside `path` and renames it into
/// place, so a failure never leaves a partial file behind.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let file_name = path
        .file_name()
        .ok_or_else(|| std::io::Error::other("the output path names no file"))?;
    let tmp = path.with_file_name(format!(".{}.tmp", file_name.to_string_lossy()));
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

/// The files of one output folder, by path relative to it.
pub type Files = BTreeMap<String, Vec<u8>>;

/// One folder being replaced: its new content staged in `tmp`, its old
/// content moved to `old` while the swap is under way.
struct Staged {
    dir: PathBuf,
    tmp: PathBuf,
    old: PathBuf,
    had_old: bool,
}

/// Writes each folder's files into a fresh folder beside it, then swaps
/// them all into place; if anything fails, every folder keeps its previous
/// content (or stays absent) and the error is returned. The parents of the
/// folders are created as needed.
pub fn write_all_or_nothing(outputs: &[(&Path, &Files)]) -> std::io::Result<()> {
    let mut staged: Vec<Staged> = Vec::new();
    let cleanup = |staged: &[Staged]| {
        for s in staged {
            let _ = std::fs::remove_dir_all(&s.tmp);
        }
    };
    // Stage every folder before touching any existing output.
    for (k, (dir, files)) in outputs.iter().enumerate() {
        let parent = match dir.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let base = dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let pid = std::process::id();
        let s = Staged {
            dir: dir.to_path_buf(),
            tmp: parent.join(format!(".{base}.tmp-{pid}-{k}")),
            old: parent.join(format!(".{base}.old-{pid}-{k}")),
            had_old: false,
        };
        let result = (|| {
            std::fs::create_dir_all(&parent)?;
            std::fs::create_dir(&s.tmp)?;
            for (rel, bytes) in files.iter() {
                let p = s.tmp.join(rel);
                if let Some(d) = p.parent() {
                    std::fs::create_dir_all(d)?;
                }
                std::fs::write(p, bytes)?;
            }
            Ok(())
        })();
        let created = s.tmp.exists();
        if created {
            staged.push(s);
        }
        if let Err(e) = result {
            cleanup(&staged);
            return Err(e);
        }
    }
    // Swap them in; on a failure, put back what was already swapped.
    for k in 0..staged.len() {
        let result = (|| {
            if staged[k].dir.exists() {
                std::fs::rename(&staged[k].dir, &staged[k].old)?;
                staged[k].had_old = true;
            }
            std::fs::rename(&staged[k].tmp, &staged[k].dir)
        })();
        if let Err(e) = result {
            if staged[k].had_old {
                let _ = std::fs::rename(&staged[k].old, &staged[k].dir);
            }
            for s in &staged[..k] {
                let _ = std::fs::remove_dir_all(&s.dir);
                if s.had_old {
                    let _ = std::fs::rename(&s.old, &s.dir);
                }
            }
            cleanup(&staged[k..]);
            return Err(e);
        }
    }
    for s in &staged {
        if s.had_old {
            std::fs::remove_dir_all(&s.old)?;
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
    fn writes_several_folders_and_replaces_old_content() {
        let d = scratch("several");
        let (a, b) = (d.join("x/a"), d.join("x/b"));
        std::fs::create_dir_all(&a).unwrap();
        std::fs::write(a.join("stale.txt"), "old").unwrap();
        let (fa, fb) = (files(&[("1.txt", "one")]), files(&[("sub/2.txt", "two")]));
        write_all_or_nothing(&[(&a, &fa), (&b, &fb)]).unwrap();
        assert_eq!(listing(&a), ["1.txt"]);
        assert_eq!(std::fs::read_to_string(b.join("sub/2.txt")).unwrap(), "two");
        // Nothing but the two folders is left in their parent.
        assert_eq!(listing(&d.join("x")), ["a", "b"]);
    }

    #[test]
    fn a_failure_leaves_every_folder_as_it_was() {
        let d = scratch("failure");
        let a = d.join("a");
        std::fs::create_dir_all(&a).unwrap();
        std::fs::write(a.join("keep.txt"), "old").unwrap();
        // The second folder's parent is a file, so it cannot be staged.
        std::fs::write(d.join("blocker"), "").unwrap();
        let bad = d.join("blocker/b");
        let f = files(&[("new.txt", "new")]);
        assert!(write_all_or_nothing(&[(&a, &f), (&bad, &f)]).is_err());
        assert_eq!(listing(&a), ["keep.txt"]);
        assert_eq!(listing(&d), ["a", "blocker"]);
    }
}
