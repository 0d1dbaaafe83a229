//! The SPH progress bar on a real terminal (docs/usage.md §2): fitted to the
//! terminal's width, and gone before the run's summary is printed, so the
//! summary starts on a line of its own. Runs `roughbed sph` under a
//! pseudo-terminal of 60 columns (util-linux `script`); skipped where
//! `script` is not available.

use std::process::Command;

use crate::util::tmp;

/// Terminal output split into the lines a reader sees: ANSI escape
/// sequences removed, carriage returns (the bar redrawing itself) and
/// newlines both end a line.
fn screen_lines(raw: &[u8]) -> Vec<String> {
    let text = String::from_utf8_lossy(raw);
    let mut out = String::new();
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '\u{1b}' {
            // CSI: ESC [ parameters final-letter
            if chars.peek() == Some(&'[') {
                chars.next();
                for d in chars.by_ref() {
                    if d.is_ascii_alphabetic() {
                        break;
                    }
                }
            }
            continue;
        }
        out.push(c);
    }
    out.split(['\r', '\n']).map(str::to_string).collect()
}

#[test]
fn progress_bar_fits_the_terminal_and_ends_before_the_summary() {
    if !cfg!(target_os = "linux") || Command::new("script").arg("--version").output().is_err() {
        eprintln!("skipped: util-linux `script` is not available");
        return;
    }
    let dir = tmp("progress");
    let exe = env!("CARGO_BIN_EXE_roughbed");
    let cmd = format!(
        "stty cols 60 rows 20; {exe} sph --set sph.particle_spacing=0.004 --init rest --t-end 0.5 --out {}",
        dir.display()
    );
    let out = Command::new("script")
        .args(["-qec", &cmd, "/dev/null"])
        .output()
        .expect("script runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let lines = screen_lines(&out.stdout);
    let bars: Vec<&String> = lines
        .iter()
        .filter(|l| l.contains("] ") && l.contains("eta"))
        .collect();
    assert!(
        !bars.is_empty(),
        "no progress bar drawn:\n{}",
        lines.join("\n")
    );
    for b in &bars {
        assert!(
            b.chars().count() <= 60,
            "bar wider than the 60-column terminal: {b:?}"
        );
    }
    let summary = lines
        .iter()
        .find(|l| l.contains("particle-steps/s, dt ="))
        .unwrap_or_else(|| panic!("no summary line:\n{}", lines.join("\n")));
    assert!(
        summary.starts_with("kazemi2017: t = "),
        "summary shares its line with the bar: {summary:?}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
