//! The output contract of the binary, case by case: sctc replaces or
//! removes only files it wrote itself (the manifest in `DIR/.sctc/`),
//! refuses a path taken by a user's file before touching anything, writes
//! a single file through an unpredictable temporary name, survives being
//! killed, and lets concurrent builds into one folder take turns.

use crate::common::sctc;
use crate::oracle::scratch;
use std::collections::BTreeSet;
use std::path::Path;

fn spec(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("specs")
        .join(name)
        .display()
        .to_string()
}

/// A tiny specification whose one automaton is named `name`.
fn tiny(dir: &Path, name: &str) -> String {
    let p = dir.join(format!("{name}.sct"));
    std::fs::write(
        &p,
        format!("controllable a;\nplant {name} {{ initial 0; marked 0; 0 -a-> 0; }}\n"),
    )
    .unwrap();
    p.display().to_string()
}

fn listing(d: &Path) -> BTreeSet<String> {
    std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect()
}

/// The files the manifest of `dir` lists.
fn manifest(dir: &Path) -> BTreeSet<String> {
    std::fs::read_to_string(dir.join(".sctc/manifest"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(str::to_string)
        .collect()
}

/// The folder holds exactly one complete build: every manifest entry and
/// nothing else of sctc's, no staging left.
fn holds_one_build(dir: &Path, user: &[&str]) -> BTreeSet<String> {
    let m = manifest(dir);
    let mut expected: BTreeSet<String> = m.clone();
    expected.insert(".sctc".into());
    expected.extend(user.iter().map(|u| u.to_string()));
    assert_eq!(listing(dir), expected);
    assert_eq!(
        listing(&dir.join(".sctc")),
        ["lock", "manifest"].map(String::from).into()
    );
    assert!(m.contains("report.json"), "{m:?}");
    m
}

#[test]
fn build_into_a_folder_keeps_the_users_files() {
    let d = scratch("outputs_users_files");
    let out = d.join("project");
    std::fs::create_dir_all(out.join("src")).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    std::fs::write(out.join("src/main.c"), "int main;").unwrap();
    let (code, _, err) = sctc(&["build", &tiny(&d, "G"), "-o", "project"], &d);
    assert_eq!(code, 0, "{err}");
    let first = holds_one_build(&out, &["notes.txt", "src"]);
    assert!(first.contains("G.dot"), "{first:?}");
    // A rebuild with another automaton removes sctc's old outputs only.
    let (code, _, err) = sctc(&["build", &tiny(&d, "H"), "-o", "project"], &d);
    assert_eq!(code, 0, "{err}");
    let second = holds_one_build(&out, &["notes.txt", "src"]);
    assert!(second.contains("H.dot") && !second.contains("G.dot"));
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    assert_eq!(listing(&out.join("src")), ["main.c".to_string()].into());
}

#[test]
fn a_users_file_where_an_output_goes_is_refused_untouched() {
    let d = scratch("outputs_collision");
    let out = d.join("o");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("G.dot"), "my graph").unwrap();
    let (code, _, err) = sctc(&["build", &tiny(&d, "G"), "-o", "o"], &d);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("G.dot` exists and was not written by sctc"),
        "{err}"
    );
    assert!(err.contains("nothing was written"), "{err}");
    assert_eq!(
        std::fs::read_to_string(out.join("G.dot")).unwrap(),
        "my graph"
    );
    assert_eq!(listing(&out), ["G.dot".to_string()].into());
}

#[test]
fn build_onto_a_regular_file_is_refused_before_touching_it() {
    let d = scratch("outputs_onto_file");
    std::fs::write(d.join("thesis.tex"), "years of work").unwrap();
    let before = listing(&d);
    let (code, _, err) = sctc(
        &["build", &spec("small_factory.sct"), "-o", "thesis.tex"],
        &d,
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("exists and is not a folder"), "{err}");
    assert!(err.contains("nothing was written"), "{err}");
    assert_eq!(
        std::fs::read_to_string(d.join("thesis.tex")).unwrap(),
        "years of work"
    );
    assert_eq!(listing(&d), before);
}

#[test]
fn gen_output_never_follows_a_planted_link() {
    let d = scratch("outputs_symlink");
    let fixture = |n: &str| {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fixtures/small_factory")
            .join(n)
            .display()
            .to_string()
    };
    std::fs::write(d.join("victim"), "precious").unwrap();
    // The temporary names of the old writer, planted as links.
    for tmp in [".sup.gen.tmp", ".sctc-sup.gen.tmp"] {
        std::os::unix::fs::symlink(d.join("victim"), d.join(tmp)).unwrap();
    }
    let (code, _, err) = sctc(
        &[
            "compose",
            &fixture("mach1.gen"),
            &fixture("mach2.gen"),
            "-o",
            "sup.gen",
        ],
        &d,
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        std::fs::read_to_string(d.join("victim")).unwrap(),
        "precious"
    );
    assert!(
        std::fs::read_to_string(d.join("sup.gen"))
            .unwrap()
            .starts_with("<Generator")
    );
    let expected: BTreeSet<String> = [".sctc-sup.gen.tmp", ".sup.gen.tmp", "sup.gen", "victim"]
        .map(String::from)
        .into();
    assert_eq!(listing(&d), expected, "a temporary file was left behind");
    // A folder where the output file should go is refused.
    std::fs::create_dir(d.join("dir.gen")).unwrap();
    let (code, _, err) = sctc(
        &[
            "compose",
            &fixture("mach1.gen"),
            &fixture("mach2.gen"),
            "-o",
            "dir.gen",
        ],
        &d,
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("is a folder, not a file"), "{err}");
}

#[test]
fn a_killed_build_leaves_no_staging_behind() {
    let d = scratch("outputs_killed");
    let spec = spec("formation.sct");
    // Kill builds at several points of their run (some before, some while
    // writing); whatever is left, the next build cleans up.
    for delay_ms in [50u64, 150, 300, 600, 900] {
        let mut child = crate::common::sctc_command()
            .args(["build", &spec, "-o", "o"])
            .current_dir(&d)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        let _ = child.kill();
        let _ = child.wait();
    }
    let (code, _, err) = sctc(&["build", &spec, "-o", "o"], &d);
    assert_eq!(code, 0, "{err}");
    assert_eq!(listing(&d), ["o".to_string()].into());
    holds_one_build(&d.join("o"), &[]);
}

#[test]
fn concurrent_builds_into_one_folder_take_turns() {
    let d = scratch("outputs_concurrent");
    let specs: Vec<String> = ["G", "H", "K", "M"].iter().map(|n| tiny(&d, n)).collect();
    let children: Vec<_> = specs
        .iter()
        .map(|s| {
            crate::common::sctc_command()
                .args(["build", s, "-o", "o"])
                .current_dir(&d)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for c in children {
        let o = c.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(0), "{o:?}");
    }
    let files = holds_one_build(&d.join("o"), &[]);
    // One complete build: the files of exactly one of the four specs.
    let dots: Vec<&String> = files.iter().filter(|f| f.ends_with(".dot")).collect();
    assert_eq!(dots.len(), 1, "{files:?}");
    let specs_dir: BTreeSet<String> = listing(&d);
    let expected: BTreeSet<String> = ["G.sct", "H.sct", "K.sct", "M.sct", "o"]
        .map(String::from)
        .into();
    assert_eq!(specs_dir, expected);
}

/// Issue 19: a manifest planted in an output folder (one copied from
/// someone else's archive) listed paths outside it, and `build` deleted
/// them. Each form is refused with the manifest's line (exit 2), and the
/// file it names survives.
#[test]
fn a_planted_manifest_never_deletes_outside_the_folder() {
    let d = scratch("outputs_planted_manifest");
    let spec = spec("small_factory.sct");
    for (entry, link) in [
        ("../victim.txt", false),
        ("../../victim.txt", false),
        ("d/../../victim.txt", false),
        ("./../victim.txt", false),
        ("up/victim.txt", true),
    ] {
        let _ = std::fs::remove_dir_all(d.join("a"));
        let out = d.join("a/out");
        std::fs::create_dir_all(out.join(".sctc")).unwrap();
        // `../x`, `d/../../x`, `./../x` and `up/x` name a/victim.txt;
        // `../../x` names victim.txt beside `a`.
        std::fs::write(d.join("a/victim.txt"), "precious").unwrap();
        std::fs::write(d.join("victim.txt"), "precious").unwrap();
        if link {
            std::os::unix::fs::symlink("..", out.join("up")).unwrap();
        }
        std::fs::write(
            out.join(".sctc/manifest"),
            format!("# Files written by sctc into this folder, one per line. sctc replaces or removes only these.\n{entry}\n"),
        )
        .unwrap();
        let (code, _, err) = sctc(&["build", &spec, "-o", "a/out"], &d);
        assert_eq!(code, 2, "{entry}: {err}");
        assert!(
            err.contains(&format!(".sctc/manifest:2: the manifest lists `{entry}`")),
            "{entry}: {err}"
        );
        assert!(err.contains("nothing was written"), "{entry}: {err}");
        for v in [d.join("a/victim.txt"), d.join("victim.txt")] {
            assert_eq!(std::fs::read_to_string(&v).unwrap(), "precious", "{entry}");
        }
        let expected: BTreeSet<String> = if link {
            [".sctc", "up"].map(String::from).into()
        } else {
            [".sctc".to_string()].into()
        };
        assert_eq!(listing(&out), expected, "{entry}: the folder was touched");
    }
}
