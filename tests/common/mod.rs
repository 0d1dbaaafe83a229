//! Helpers shared by the CLI integration tests: run the real binary and
//! check how it fails.
#![allow(dead_code)] // each test binary uses its own subset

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
