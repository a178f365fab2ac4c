//! The run cache of `simulate` (driver::kit, cli::cache): a second run of
//! an unchanged input takes its supervisors and move rules from the cache
//! and makes byte-identical files; any change of the input, a damaged
//! entry or a folder sctc must not trust means a full elaboration.

use super::common::{scratch, sctc_path};
use std::path::{Path, PathBuf};
use std::process::Command;

const HIT: &str = "are from the run cache";

/// `sctc simulate` with the cache in `cache` (the common runner turns the
/// cache off): (exit code, stderr).
fn simulate(cache: &Path, args: &[&str], cwd: &Path) -> (i32, String) {
    let out = Command::new(sctc_path())
        .arg("simulate")
        .args(args)
        .env_remove("SCTC_NO_CACHE")
        .env("SCTC_CACHE_DIR", cache)
        .current_dir(cwd)
        .output()
        .expect("run sctc");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Every file under `dir`, by relative path, with its bytes.
fn tree(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().to_path_buf();
                out.push((rel, std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

fn entries(cache: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(cache)
        .map(|l| l.flatten().map(|e| e.path()).collect())
        .unwrap_or_default();
    v.sort();
    v
}

fn copy_spec(from: &str, to: &Path) -> PathBuf {
    let dst = to.join(Path::new(from).file_name().unwrap());
    std::fs::copy(Path::new(env!("CARGO_MANIFEST_DIR")).join(from), &dst).unwrap();
    dst
}

#[test]
fn a_second_run_of_an_unchanged_team_file_is_served_from_the_cache_with_the_same_files() {
    let d = scratch("cache-team");
    let cache = d.join("cache");
    let spec = copy_spec("tests/it/formations/pair.sct", &d);
    let spec = spec.to_str().unwrap();
    let (code, err) = simulate(&cache, &[spec, "-o", "first"], &d);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains(HIT), "the first run elaborates: {err}");
    let (code, err) = simulate(&cache, &[spec, "-o", "second"], &d);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains(HIT), "the second run is a hit: {err}");
    assert_eq!(tree(&d.join("first")), tree(&d.join("second")));
    // An ad-hoc start flies under the cached supervisor and rule too, and
    // gives what a run without the cache gives.
    let starts = ["--start", "A=5,1", "--start", "B=5,-1"];
    let mut args = vec![spec, "-o", "adhoc_cached"];
    args.extend(starts);
    let (code, err) = simulate(&cache, &args, &d);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains(HIT), "{err}");
    let mut args = vec![spec, "-o", "adhoc_full", "--no-cache"];
    args.extend(starts);
    let (code, err) = simulate(&cache, &args, &d);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains(HIT), "--no-cache elaborates: {err}");
    assert_eq!(tree(&d.join("adhoc_cached")), tree(&d.join("adhoc_full")));
    // The folder and its one entry are the user's alone.
    use std::os::unix::fs::PermissionsExt;
    let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode(&cache), 0o700);
    let e = entries(&cache);
    assert_eq!(e.len(), 1, "{e:?}");
    assert_eq!(mode(&e[0]), 0o600);
}

#[test]
fn a_changed_file_a_changed_limit_or_a_damaged_entry_is_elaborated_again() {
    let d = scratch("cache-change");
    let cache = d.join("cache");
    let spec = copy_spec("specs/formation.sct", &d);
    let s = spec.to_str().unwrap();
    assert_eq!(simulate(&cache, &[s, "-o", "a"], &d).0, 0);
    assert!(simulate(&cache, &[s, "-o", "b"], &d).1.contains(HIT));
    // Another limit is another key: a lower one must fail as it would.
    let (_, err) = simulate(&cache, &[s, "-o", "c", "--max-states", "5000000"], &d);
    assert!(!err.contains(HIT), "{err}");
    // A changed file (one more space) is a miss.
    let text = std::fs::read_to_string(&spec).unwrap();
    std::fs::write(&spec, format!("{text} ")).unwrap();
    let (code, err) = simulate(&cache, &[s, "-o", "d"], &d);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains(HIT), "{err}");
    // A damaged entry is a miss, and is replaced by a good one.
    for e in entries(&cache) {
        let mut b = std::fs::read(&e).unwrap();
        let i = b.len() / 2;
        b[i] ^= 0xff;
        std::fs::write(&e, b).unwrap();
    }
    let (code, err) = simulate(&cache, &[s, "-o", "e"], &d);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains(HIT), "{err}");
    assert_eq!(tree(&d.join("d")), tree(&d.join("e")));
    assert!(simulate(&cache, &[s, "-o", "f"], &d).1.contains(HIT));
}

#[test]
fn a_changed_import_is_elaborated_again() {
    let d = scratch("cache-import");
    let cache = d.join("cache");
    let spec = copy_spec("specs/formation.sct", &d);
    let text = std::fs::read_to_string(&spec).unwrap();
    std::fs::write(&spec, format!("import \"extra.gen\";\n{text}")).unwrap();
    let gen_with = |state: &str| {
        format!(
            "<Generator>\n\"extra\"\n<Alphabet>\n\"tick\"\n</Alphabet>\n<States>\n\"{state}\"\n</States>\n<TransRel>\n\"{state}\" \"tick\" \"{state}\"\n</TransRel>\n<InitStates>\n\"{state}\"\n</InitStates>\n<MarkedStates>\n\"{state}\"\n</MarkedStates>\n</Generator>\n"
        )
    };
    std::fs::write(d.join("extra.gen"), gen_with("s0")).unwrap();
    let s = spec.to_str().unwrap();
    let (code, err) = simulate(&cache, &[s, "-o", "a"], &d);
    assert_eq!(code, 0, "{err}");
    assert!(simulate(&cache, &[s, "-o", "b"], &d).1.contains(HIT));
    std::fs::write(d.join("extra.gen"), gen_with("s1")).unwrap();
    let (code, err) = simulate(&cache, &[s, "-o", "c"], &d);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains(HIT), "the import changed: {err}");
}

#[test]
fn a_cache_folder_that_is_a_link_or_open_to_others_is_not_used() {
    use std::os::unix::fs::PermissionsExt;
    let d = scratch("cache-refuse");
    let spec = copy_spec("tests/it/formations/pair.sct", &d);
    let s = spec.to_str().unwrap();
    // A planted link to somewhere else: never written through.
    let elsewhere = d.join("elsewhere");
    std::fs::create_dir(&elsewhere).unwrap();
    std::fs::set_permissions(&elsewhere, std::fs::Permissions::from_mode(0o700)).unwrap();
    let link = d.join("link");
    std::os::unix::fs::symlink(&elsewhere, &link).unwrap();
    let (code, err) = simulate(&link, &[s, "-o", "a"], &d);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("running without the run cache") && err.contains("link"),
        "{err}"
    );
    assert!(entries(&elsewhere).is_empty());
    // A folder others may write in.
    let open = d.join("open");
    std::fs::create_dir(&open).unwrap();
    std::fs::set_permissions(&open, std::fs::Permissions::from_mode(0o777)).unwrap();
    let (code, err) = simulate(&open, &[s, "-o", "b"], &d);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("others may write in it"), "{err}");
    assert!(entries(&open).is_empty());
    // A planted link in place of an entry is not followed.
    let good = d.join("good");
    assert_eq!(simulate(&good, &[s, "-o", "c"], &d).0, 0);
    let entry = entries(&good).pop().unwrap();
    let target = d.join("target.kit");
    std::fs::rename(&entry, &target).unwrap();
    std::os::unix::fs::symlink(&target, &entry).unwrap();
    let (code, err) = simulate(&good, &[s, "-o", "e"], &d);
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains(HIT), "a linked entry is not read: {err}");
}

#[test]
fn concurrent_runs_share_the_cache_safely() {
    let d = scratch("cache-concurrent");
    let cache = d.join("cache");
    let spec = copy_spec("tests/it/formations/pair.sct", &d);
    let s = spec.to_str().unwrap().to_string();
    let runs: Vec<_> = (0..4)
        .map(|k| {
            let (cache, d, s) = (cache.clone(), d.clone(), s.clone());
            std::thread::spawn(move || simulate(&cache, &[&s, "-o", &format!("r{k}")], &d))
        })
        .collect();
    for r in runs {
        let (code, err) = r.join().unwrap();
        assert_eq!(code, 0, "{err}");
    }
    let first = tree(&d.join("r0"));
    for k in 1..4 {
        assert_eq!(tree(&d.join(format!("r{k}"))), first);
    }
    // One entry, no temporary file left, and it serves the next run.
    let e = entries(&cache);
    assert_eq!(e.len(), 1, "{e:?}");
    assert!(simulate(&cache, &[&s, "-o", "after"], &d).1.contains(HIT));
    assert_eq!(tree(&d.join("after")), first);
}
