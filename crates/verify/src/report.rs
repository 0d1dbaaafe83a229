//! Markdown report of a cross-check run, with tolerance checks.
//!
//! Entry points: [`Report`] (builder; [`Report::to_markdown`],
//! [`Report::write`]) and [`Check`] (one tolerance check;
//! [`Check::reason`] and [`reasons`] give the one-line reason of each failure,
//! for the report and for the command's exit message).
//!
//! The output is deterministic: sections appear in a fixed order (result line,
//! run settings, metrics, free sections in insertion order, figures,
//! failures) and numbers are formatted with a fixed number of significant
//! digits.
//!
//! A [`Check`] is either a *gate* (a failure fails the run: CI bounds from the
//! case file) or a *target* (reported with pass/miss, never fails the run:
//! the targets of docs/validation.md §1).

use std::fmt;
use std::path::Path;

use plot::num::fmt_num;

/// The closure's name in reports and run labels ("mixing length", "k-ε").
pub fn closure_label(m: physics::TurbulenceModel) -> &'static str {
    match m {
        physics::TurbulenceModel::MixingLength => "mixing length",
        physics::TurbulenceModel::Sps => "SPS-Smagorinsky",
        physics::TurbulenceModel::Laminar => "laminar",
        physics::TurbulenceModel::KEpsilon => "k-ε",
    }
}

/// How a value is compared with its tolerance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Comparison {
    /// Pass when value ≤ tolerance (errors, trends).
    AtMost,
    /// Pass when value ≥ tolerance (orders of convergence, counts).
    AtLeast,
}

impl Comparison {
    /// "≤" or "≥".
    pub fn symbol(self) -> &'static str {
        match self {
            Comparison::AtMost => "≤",
            Comparison::AtLeast => "≥",
        }
    }

    /// Whether `value` satisfies the comparison (false for a non-finite value).
    pub fn holds(self, value: f64, tolerance: f64) -> bool {
        value.is_finite()
            && match self {
                Comparison::AtMost => value <= tolerance,
                Comparison::AtLeast => value >= tolerance,
            }
    }
}

impl fmt::Display for Comparison {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.symbol())
    }
}

/// One tolerance check: `value` (comparison) `tolerance`.
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// What is checked, e.g. "E_u (mixing length, d_p = 4 mm)".
    pub name: String,
    /// Measured value (units as in the name; usually dimensionless).
    pub value: f64,
    /// Bound (same units as `value`).
    pub tolerance: f64,
    /// ≤ or ≥.
    pub comparison: Comparison,
    /// Result: the value is finite and satisfies the comparison.
    pub passed: bool,
    /// A gate fails the run when it fails; a target is only reported.
    pub gate: bool,
    /// Optional context for the table and the failure line (e.g. "21 bins,
    /// 0 < z < 0.0448 m"); may be empty.
    pub detail: String,
}

impl Check {
    /// A gating check; `passed` is computed.
    pub fn new(
        name: impl Into<String>,
        value: f64,
        comparison: Comparison,
        tolerance: f64,
    ) -> Check {
        Check {
            name: name.into(),
            value,
            tolerance,
            comparison,
            passed: comparison.holds(value, tolerance),
            gate: true,
            detail: String::new(),
        }
    }

    /// value ≤ tolerance (gate).
    pub fn at_most(name: impl Into<String>, value: f64, tolerance: f64) -> Check {
        Check::new(name, value, Comparison::AtMost, tolerance)
    }

    /// value ≥ tolerance (gate).
    pub fn at_least(name: impl Into<String>, value: f64, tolerance: f64) -> Check {
        Check::new(name, value, Comparison::AtLeast, tolerance)
    }

    /// A check whose outcome is decided elsewhere (e.g. "errors decrease"):
    /// `value` is 1 when it holds, 0 otherwise, against "≥ 1".
    pub fn condition(name: impl Into<String>, holds: bool, detail: impl Into<String>) -> Check {
        Check::at_least(name, if holds { 1.0 } else { 0.0 }, 1.0).with_detail(detail)
    }

    /// The same check as a reported target that never fails the run.
    pub fn target(mut self) -> Check {
        self.gate = false;
        self
    }

    /// The same check with context text.
    pub fn with_detail(mut self, detail: impl Into<String>) -> Check {
        self.detail = detail.into();
        self
    }

    /// Whether this check fails the run.
    pub fn fails_run(&self) -> bool {
        self.gate && !self.passed
    }

    /// Table text of the result: "pass", "FAIL", or "miss (target)".
    pub fn outcome(&self) -> &'static str {
        match (self.passed, self.gate) {
            (true, _) => "pass",
            (false, true) => "FAIL",
            (false, false) => "miss (target)",
        }
    }

    /// One-line reason when the check did not pass, e.g.
    /// "E_u (d_p = 4 mm) = 0.0834, must be ≤ 0.05"; `None` when it passed.
    pub fn reason(&self) -> Option<String> {
        if self.passed {
            return None;
        }
        let value = if self.value.is_finite() {
            fmt_num(self.value)
        } else {
            format!("{} (not finite)", self.value)
        };
        let mut s = format!(
            "{} = {}, must be {} {}",
            self.name,
            value,
            self.comparison,
            fmt_num(self.tolerance)
        );
        if !self.detail.is_empty() {
            s.push_str(&format!(" ({})", self.detail));
        }
        if !self.gate {
            s.push_str(" [target]");
        }
        Some(s)
    }
}

/// One-line reasons of the failed *gating* checks, in order (the one
/// definition: [`Report::reasons`] calls it too).
pub fn reasons<'a>(checks: impl IntoIterator<Item = &'a Check>) -> Vec<String> {
    checks
        .into_iter()
        .filter(|c| c.gate)
        .filter_map(Check::reason)
        .collect()
}

/// A Markdown table; `|` in cells is escaped and newlines become spaces.
/// Rows shorter than the header are padded with empty cells.
pub fn markdown_table(headers: &[&str], rows: &[Vec<String>]) -> String {
    let cell = |s: &str| s.replace('|', "\\|").replace(['\r', '\n'], " ");
    let mut out = String::new();
    out.push_str("| ");
    out.push_str(
        &headers
            .iter()
            .map(|h| cell(h))
            .collect::<Vec<_>>()
            .join(" | "),
    );
    out.push_str(" |\n|");
    for _ in headers {
        out.push_str("---|");
    }
    out.push('\n');
    for r in rows {
        let mut cells: Vec<String> = r.iter().map(|c| cell(c)).collect();
        cells.resize(headers.len().max(cells.len()), String::new());
        out.push_str("| ");
        out.push_str(&cells.join(" | "));
        out.push_str(" |\n");
    }
    out
}

#[derive(Debug, Clone, PartialEq)]
enum Row {
    Check(Check),
    Info { name: String, value: String },
}

/// Builder of the Markdown report.
///
/// ```
/// use verify::report::{Check, Report};
/// let mut r = Report::new("verify");
/// r.setting("d_p", "0.004 m")
///     .check(Check::at_most("E_u", 0.08, 0.05))
///     .metric("E_u (SPS)", "0.41");
/// assert!(!r.passed());
/// assert_eq!(r.reasons(), vec!["E_u = 0.08, must be ≤ 0.05"]);
/// assert!(r.to_markdown().contains("| E_u | 0.08 | ≤ 0.05 | FAIL |"));
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Report {
    title: String,
    settings: Vec<(String, String)>,
    rows: Vec<Row>,
    sections: Vec<(String, String)>,
    images: Vec<(String, String)>,
}

impl Report {
    /// An empty report.
    pub fn new(title: impl Into<String>) -> Report {
        Report {
            title: title.into(),
            ..Report::default()
        }
    }

    /// Add a run setting (key/value row), e.g. ("d_p", "0.004 m").
    pub fn setting(&mut self, key: impl Into<String>, value: impl Into<String>) -> &mut Report {
        self.settings.push((key.into(), value.into()));
        self
    }

    /// Add the 1-D reference's discharge, mean velocity and surface
    /// velocity as a setting row.
    pub fn reference_flow(&mut self, s: &column::Summary) -> &mut Report {
        self.setting(
            "1-D q, U, u_surface",
            format!(
                "{:.5} m²/s, {:.4} m/s, {:.4} m/s",
                s.q, s.u_mean, s.u_surface
            ),
        )
    }

    /// Add a tolerance check to the metrics table.
    pub fn check(&mut self, check: Check) -> &mut Report {
        self.rows.push(Row::Check(check));
        self
    }

    /// Add a reported-only metric (no tolerance) to the metrics table.
    pub fn metric(&mut self, name: impl Into<String>, value: impl Into<String>) -> &mut Report {
        self.rows.push(Row::Info {
            name: name.into(),
            value: value.into(),
        });
        self
    }

    /// Add a free section (`body` is Markdown), after the metrics table.
    pub fn section(&mut self, heading: impl Into<String>, body: impl Into<String>) -> &mut Report {
        self.sections.push((heading.into(), body.into()));
        self
    }

    /// Add a section holding a table ([`markdown_table`]).
    pub fn table(
        &mut self,
        heading: impl Into<String>,
        headers: &[&str],
        rows: &[Vec<String>],
    ) -> &mut Report {
        self.section(heading, markdown_table(headers, rows))
    }

    /// Add a figure: `path` relative to the report (e.g. "velocity.svg").
    pub fn image(&mut self, caption: impl Into<String>, path: impl Into<String>) -> &mut Report {
        self.images.push((caption.into(), path.into()));
        self
    }

    /// All checks, in insertion order.
    pub fn checks(&self) -> Vec<&Check> {
        self.rows
            .iter()
            .filter_map(|r| match r {
                Row::Check(c) => Some(c),
                Row::Info { .. } => None,
            })
            .collect()
    }

    /// Gating checks that failed.
    pub fn failures(&self) -> Vec<&Check> {
        self.checks()
            .into_iter()
            .filter(|c| c.fails_run())
            .collect()
    }

    /// True when no gating check failed.
    pub fn passed(&self) -> bool {
        self.failures().is_empty()
    }

    /// One-line reasons of the failed gating checks.
    pub fn reasons(&self) -> Vec<String> {
        reasons(self.checks())
    }

    /// The report as Markdown.
    pub fn to_markdown(&self) -> String {
        let mut md = format!("# {}\n\n", self.title.replace('\n', " "));
        let checks = self.checks();
        let gates = checks.iter().filter(|c| c.gate).count();
        let failed = self.failures().len();
        let missed = checks.iter().filter(|c| !c.gate && !c.passed).count();
        if failed == 0 {
            md.push_str(&format!(
                "**Result: PASS** — all {gates} gated checks passed"
            ));
        } else {
            md.push_str(&format!(
                "**Result: FAIL** — {failed} of {gates} gated checks failed"
            ));
        }
        if missed > 0 {
            md.push_str(&format!("; {missed} target(s) missed"));
        }
        md.push_str(".\n\n");

        if !self.settings.is_empty() {
            md.push_str("## Run settings\n\n");
            let rows: Vec<Vec<String>> = self
                .settings
                .iter()
                .map(|(k, v)| vec![k.clone(), v.clone()])
                .collect();
            md.push_str(&markdown_table(&["setting", "value"], &rows));
            md.push('\n');
        }

        if !self.rows.is_empty() {
            md.push_str("## Metrics\n\n");
            let rows: Vec<Vec<String>> = self
                .rows
                .iter()
                .map(|r| match r {
                    Row::Check(c) => {
                        let name = if c.detail.is_empty() {
                            c.name.clone()
                        } else {
                            format!("{} ({})", c.name, c.detail)
                        };
                        let kind = if c.gate { "" } else { " (target)" };
                        vec![
                            name,
                            fmt_num(c.value),
                            format!("{} {}{}", c.comparison, fmt_num(c.tolerance), kind),
                            c.outcome().to_string(),
                        ]
                    }
                    Row::Info { name, value } => {
                        vec![name.clone(), value.clone(), "—".into(), "reported".into()]
                    }
                })
                .collect();
            md.push_str(&markdown_table(
                &["metric", "value", "tolerance", "result"],
                &rows,
            ));
            md.push('\n');
        }

        for (heading, body) in &self.sections {
            md.push_str(&format!(
                "## {}\n\n{}\n",
                heading.replace('\n', " "),
                body.trim_end()
            ));
            md.push('\n');
        }

        if !self.images.is_empty() {
            md.push_str("## Figures\n\n");
            for (caption, path) in &self.images {
                let caption = caption.replace(['[', ']', '\n'], " ");
                md.push_str(&format!("![{caption}]({})\n\n", path.replace(' ', "%20")));
            }
        }

        md.push_str("## Failures\n\n");
        let reasons = self.reasons();
        if reasons.is_empty() {
            md.push_str("None.\n");
        } else {
            for r in reasons {
                md.push_str(&format!("- {}\n", r.replace('\n', " ")));
            }
        }
        md
    }

    /// Write the Markdown atomically to `path`.
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        physics::io::atomic_write(path, self.to_markdown().as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pulldown_cmark::{Event, Options, Parser, Tag, TagEnd};

    /// Rows (header excluded) of every table, in order, as cell texts.
    fn tables(md: &str) -> Vec<Vec<Vec<String>>> {
        let mut out: Vec<Vec<Vec<String>>> = Vec::new();
        let (mut in_head, mut row, mut cell) = (false, Vec::new(), String::new());
        for ev in Parser::new_ext(md, Options::ENABLE_TABLES) {
            match ev {
                Event::Start(Tag::Table(_)) => out.push(Vec::new()),
                Event::Start(Tag::TableHead) => in_head = true,
                Event::End(TagEnd::TableHead) => {
                    in_head = false;
                    row.clear();
                }
                Event::Start(Tag::TableCell) => cell.clear(),
                Event::End(TagEnd::TableCell) => row.push(cell.clone()),
                Event::End(TagEnd::TableRow) if !in_head => {
                    out.last_mut()
                        .expect("in table")
                        .push(std::mem::take(&mut row));
                }
                Event::Text(t) | Event::Code(t) => cell.push_str(&t),
                _ => {}
            }
        }
        out
    }

    /// Items of every bullet list, as text.
    fn list_items(md: &str) -> Vec<String> {
        let mut out = Vec::new();
        let mut cur: Option<String> = None;
        for ev in Parser::new_ext(md, Options::ENABLE_TABLES) {
            match ev {
                Event::Start(Tag::Item) => cur = Some(String::new()),
                Event::End(TagEnd::Item) => out.extend(cur.take()),
                Event::Text(t) => {
                    if let Some(c) = cur.as_mut() {
                        c.push_str(&t)
                    }
                }
                _ => {}
            }
        }
        out
    }

    fn sample() -> Report {
        let mut r = Report::new("roughbed verify — kazemi2017");
        r.setting("case", "kazemi2017")
            .setting("d_p", "0.004 m")
            .setting("closure | scheme", "mixing-length | wendland");
        r.check(Check::at_most("E_u (mixing length)", 0.034, 0.12))
            .check(Check::at_most("E_τ total", 0.061, 0.05).with_detail("19 bins"))
            .check(Check::at_most("E_u target", 0.034, 0.03).target())
            .check(Check::at_most("|q trend|", f64::NAN, 0.01))
            .check(Check::at_least("observed order", 1.2, 1.0))
            .metric("E_u (SPS)", "0.41");
        r.section("Notes", "Started from 0.7 × the 1-D profile.\n");
        r.table(
            "Convergence",
            &["d_p (m)", "E_u"],
            &[vec!["0.004".into(), "0.08".into()]],
        );
        r.image("(a) velocity", "velocity.svg");
        r
    }

    #[test]
    fn comparison_and_reasons() {
        assert!(Check::at_most("a", 0.05, 0.05).passed);
        assert!(!Check::at_most("a", 0.0500001, 0.05).passed);
        assert!(Check::at_least("p", 2.0, 1.5).passed);
        assert!(!Check::at_least("p", 1.0, 1.5).passed);
        assert!(!Check::at_most("nan", f64::NAN, 1.0).passed);
        assert!(!Check::at_least("nan", f64::NAN, -1.0).passed);
        assert_eq!(Check::at_most("a", 0.01, 0.05).reason(), None);
        assert_eq!(
            Check::at_most("E_u (d_p = 4 mm)", 0.0834, 0.05)
                .reason()
                .unwrap(),
            "E_u (d_p = 4 mm) = 0.0834, must be ≤ 0.05"
        );
        assert_eq!(
            Check::at_most("trend", f64::NAN, 0.01).reason().unwrap(),
            "trend = NaN (not finite), must be ≤ 0.01"
        );
        assert_eq!(
            Check::at_least("p", 0.5, 1.0)
                .with_detail("4→2 mm")
                .reason()
                .unwrap(),
            "p = 0.5, must be ≥ 1 (4→2 mm)"
        );
        let c = Check::condition("errors decrease", false, "0.08, 0.09");
        assert!(c.fails_run());
        assert!(Check::condition("steady", true, "").passed);
        let checks = [
            Check::at_most("a", 2.0, 1.0),
            Check::at_most("b", 0.5, 1.0),
            Check::at_most("c", 2.0, 1.0).target(),
        ];
        assert_eq!(reasons(&checks), vec!["a = 2, must be ≤ 1"]);
    }

    #[test]
    fn markdown_has_tables_rows_and_failures() {
        let r = sample();
        assert!(!r.passed());
        let md = r.to_markdown();
        let t = tables(&md);
        assert_eq!(t.len(), 3, "{md}");
        // settings: 3 rows of 2 cells, the escaped '|' survives as text
        assert_eq!(t[0].len(), 3);
        assert!(t[0].iter().all(|row| row.len() == 2));
        assert_eq!(t[0][2][0], "closure | scheme");
        // metrics: 5 checks + 1 reported metric, 4 cells each
        assert_eq!(t[1].len(), 6, "{md}");
        assert!(t[1].iter().all(|row| row.len() == 4));
        assert_eq!(
            t[1][1],
            vec!["E_τ total (19 bins)", "0.061", "≤ 0.05", "FAIL"]
        );
        assert_eq!(t[1][2][3], "miss (target)");
        assert_eq!(t[1][3][1], "NaN");
        assert_eq!(t[1][5], vec!["E_u (SPS)", "0.41", "—", "reported"]);
        // convergence table from the free section
        assert_eq!(t[2], vec![vec!["0.004", "0.08"]]);
        // failures: one line per failed gate, targets excluded
        let items = list_items(&md);
        assert_eq!(
            items,
            vec![
                "E_τ total = 0.061, must be ≤ 0.05 (19 bins)",
                "|q trend| = NaN (not finite), must be ≤ 0.01",
            ]
        );
        assert_eq!(items, r.reasons());
        assert!(md.contains("**Result: FAIL** — 2 of 4 gated checks failed; 1 target(s) missed."));
        assert!(md.contains("![(a) velocity](velocity.svg)"));
        // deterministic
        assert_eq!(md, sample().to_markdown());
    }

    #[test]
    fn passing_report() {
        let mut r = Report::new("ok");
        r.check(Check::at_most("E_u", 0.01, 0.05));
        assert!(r.passed());
        let md = r.to_markdown();
        assert!(md.contains("**Result: PASS** — all 1 gated checks passed."));
        assert!(md.ends_with("## Failures\n\nNone.\n"));
        assert!(list_items(&md).is_empty());
        // empty report is still valid
        let md = Report::new("empty").to_markdown();
        assert!(tables(&md).is_empty());
        assert!(md.starts_with("# empty\n"));
    }

    #[test]
    fn table_pads_short_rows() {
        let t = markdown_table(
            &["a", "b"],
            &[vec!["1".into()], vec!["x\ny".into(), "2".into()]],
        );
        assert_eq!(t, "| a | b |\n|---|---|\n| 1 |  |\n| x y | 2 |\n");
    }

    #[test]
    fn write_report() {
        let dir =
            std::env::temp_dir().join(format!("roughbed-verify-report-{}", std::process::id()));
        let p = dir.join("report.md");
        sample().write(&p).unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), sample().to_markdown());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
