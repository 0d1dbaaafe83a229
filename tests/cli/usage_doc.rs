//! docs/usage.md shows the output of the current program: every `sh` block
//! of the tutorial that holds one quick `roughbed` command (column, cases,
//! spinup, sweep without SPH, and commands whose documented output is an
//! error) and is followed by a `text` block is run, in a directory holding
//! the tutorial's `gravel.toml`, and must print every line of that block, in
//! order. A line with `...` matches any output line that starts with the
//! text before the `...`; a line that is only `...` is skipped. The long SPH
//! runs of the tutorial are not run here.

use std::path::PathBuf;

use crate::util::roughbed;

struct Block {
    lang: String,
    lines: Vec<String>,
    /// Line index of the opening fence and of the closing fence.
    start: usize,
    end: usize,
}

fn blocks(text: &str) -> Vec<Block> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        if let Some(lang) = lines[i].strip_prefix("```") {
            let start = i;
            let mut body = Vec::new();
            i += 1;
            while i < lines.len() && !lines[i].starts_with("```") {
                body.push(lines[i].to_string());
                i += 1;
            }
            out.push(Block {
                lang: lang.trim().to_string(),
                lines: body,
                start,
                end: i,
            });
        }
        i += 1;
    }
    out
}

/// Split a command line into words (single and double quotes).
fn words(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quote: Option<char> = None;
    let mut any = false;
    for c in line.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), c) => cur.push(c),
            (None, '\'' | '"') => {
                quote = Some(c);
                any = true;
            }
            (None, c) if c.is_whitespace() => {
                if any || !cur.is_empty() {
                    out.push(std::mem::take(&mut cur));
                    any = false;
                }
            }
            (None, c) => cur.push(c),
        }
    }
    if any || !cur.is_empty() {
        out.push(cur);
    }
    out
}

fn quick(args: &[String], expected: &[String]) -> bool {
    // a documented failure ends early (bad input, a blow-up in a few steps)
    let errors_only = expected.iter().any(|l| l.starts_with("error:"));
    match args.first().map(String::as_str) {
        Some("column" | "cases" | "spinup") => true,
        Some("sweep") => !args.iter().any(|a| a == "--sph"),
        Some("sph") => errors_only,
        _ => false, // verify, converge: minutes of SPH
    }
}

#[test]
fn usage_md_outputs_match_the_program() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("docs/usage.md")).unwrap();
    let bs = blocks(&text);
    let all: Vec<&str> = text.lines().collect();
    // the tutorial's gravel.toml, from its heredoc
    let dir = std::env::temp_dir().join(format!("roughbed-usage-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let gravel = bs
        .iter()
        .find(|b| {
            b.lines
                .first()
                .is_some_and(|l| l.contains("cat > gravel.toml"))
        })
        .expect("the gravel.toml heredoc");
    let body: Vec<&str> = gravel.lines[1..]
        .iter()
        .take_while(|l| l.as_str() != "EOF")
        .map(String::as_str)
        .collect();
    std::fs::write(dir.join("gravel.toml"), body.join("\n") + "\n").unwrap();

    let mut checked = 0;
    let mut failures = Vec::new();
    for w in bs.windows(2) {
        let (cmd, out) = (&w[0], &w[1]);
        if cmd.lang != "sh" || out.lang != "text" {
            continue;
        }
        if !all[cmd.end + 1..out.start]
            .iter()
            .all(|l| l.trim().is_empty())
        {
            continue; // prose between: the text block is not this command's output
        }
        let cmds: Vec<&String> = cmd
            .lines
            .iter()
            .filter(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
            .collect();
        if cmds.len() != 1 {
            continue;
        }
        let line = cmds[0].trim();
        if line.contains('|') || line.contains('>') || line.contains("&&") {
            continue;
        }
        let ws = words(line);
        if ws.first().map(String::as_str) != Some("roughbed") {
            continue;
        }
        let args = ws[1..].to_vec();
        if !quick(&args, &out.lines) {
            continue;
        }
        let o = roughbed().args(&args).current_dir(&dir).output().unwrap();
        let (so, se) = (
            String::from_utf8_lossy(&o.stdout).into_owned(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        );
        let printed = format!("{se}{so}");
        // stderr and stdout are matched each in its own order
        let streams: [Vec<&str>; 2] = [
            se.lines().map(str::trim_end).collect(),
            so.lines().map(str::trim_end).collect(),
        ];
        let mut at = [0usize; 2];
        for want in &out.lines {
            let want = want.trim_end();
            if want.trim().is_empty() || want.trim() == "..." {
                continue;
            }
            let matches = |g: &&str| match want.split_once("...") {
                Some((prefix, _)) => g.starts_with(prefix.trim_end()),
                None => *g == want,
            };
            let hit =
                (0..2).find_map(|i| streams[i][at[i]..].iter().position(matches).map(|k| (i, k)));
            match hit {
                Some((i, k)) => at[i] += k + 1,
                None => {
                    failures.push(format!(
                        "docs/usage.md line {}: `{line}` no longer prints\n  {want}\nit prints:\n{printed}",
                        out.start + 1
                    ));
                    break;
                }
            }
        }
        checked += 1;
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(checked >= 8, "only {checked} documented commands checked");
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    println!("{checked} documented commands print what docs/usage.md shows");
}
