//! What a new user would lose or be misled by, each through the binary
//! (docs/usage.md §4, §1.2, §2): outputs never replace an earlier run or an
//! input, a grain-size override gives the bed geometry it implies, values
//! outside the range of rivers and flumes are warned with their likely
//! cause. Each test's comment says what the user would otherwise lose.
//! SPH children run on one thread and at 4 mm, for a few hundredths of a
//! second of physical time.

use std::path::{Path, PathBuf};

mod long_runs;
mod messages;
mod outputs;
mod warnings;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// The arguments of a short paper-case SPH run: 4 mm, from rest, to
/// `t_end` (s), one thread, into `out`.
fn sph_args<'a>(out: &'a Path, t_end: &'a str) -> Vec<&'a str> {
    vec![
        "sph",
        "--set",
        "sph.particle_spacing=0.004",
        "--init",
        "rest",
        "--t-end",
        t_end,
        "--threads",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]
}
