//! Helpers shared by the CLI integration tests: run the real binary, check
//! how it fails, and give each test its own scratch directory.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The binary, run from the repository root.
pub fn roughbed() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_roughbed"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// Run with `args`, collecting the output.
pub fn run(args: &[&str]) -> Output {
    roughbed().args(args).output().expect("run roughbed")
}

/// Standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Standard output as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// `args` succeed and print JSON on stdout: the parsed document.
pub fn stdout_json(args: &[&str]) -> serde_json::Value {
    let o = run(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("valid JSON")
}

/// `args` fail with exit code `code`, no panic, and stderr contains every needle.
pub fn fails(args: &[&str], code: i32, needles: &[&str]) -> String {
    let o = run(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: missing `{n}` in: {err}");
    }
    err
}

/// Bad input: exit 2, no panic, stderr contains every needle.
pub fn rejects(args: &[&str], needles: &[&str]) -> String {
    fails(args, 2, needles)
}

/// A scratch path `roughbed-<name>-<pid>` in the temp directory, absent
/// (removed if an earlier run left it). The tests run side by side in one
/// process, so `name` starts with the module's prefix and is unique.
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("roughbed-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// [`tmp`], created empty.
pub fn tmp_dir(name: &str) -> PathBuf {
    let d = tmp(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A file's text; the panic names the file.
pub fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// A JSON file, parsed; the panic names the file.
pub fn read_json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&read(p)).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}
