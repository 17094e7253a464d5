//! The validation report: `report.md` and `report.html` (a table of measured value, reference,
//! tolerance, the target and pass/fail per check, then every plot) and `report.json`.

use super::Check;
use crate::output::atomic;
use serde::Serialize;
use std::path::Path;

/// The checks and plots of one validation case.
#[derive(Debug, Clone, Serialize)]
pub struct CaseResult {
    pub case: String,
    pub description: String,
    pub checks: Vec<Check>,
    /// Plot files relative to the report folder.
    pub plots: Vec<String>,
    pub wall_s: f64,
}

/// A whole validation.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub level: String,
    pub cases: Vec<CaseResult>,
    pub wall_s: f64,
    /// Cases run at a time, each on one thread.
    pub threads: usize,
}

impl Report {
    pub fn checks(&self) -> impl Iterator<Item = &Check> {
        self.cases.iter().flat_map(|c| &c.checks)
    }
    pub fn failed(&self) -> usize {
        self.checks().filter(|c| !c.pass).count()
    }
    pub fn passed(&self) -> bool {
        self.failed() == 0
    }
}

fn verdict(c: &Check) -> (&'static str, &'static str) {
    (
        if c.pass { "pass" } else { "**FAIL**" },
        if c.target_met { "yes" } else { "no" },
    )
}

/// The table of checks as Markdown (also for the README).
pub fn markdown_table(r: &Report) -> String {
    let mut s = String::from(
        "| case | check | measured | reference | tolerance (pass criterion) | issue target | result | target met |\n|---|---|---|---|---|---|---|---|\n",
    );
    for c in r.checks() {
        let (v, m) = verdict(c);
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {v} | {m} |\n",
            c.case, c.name, c.measured, c.reference, c.tolerance, c.target
        ));
    }
    s
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Write `report.md`, `report.html` and `report.json` into `out`.
pub fn write_report(out: &Path, r: &Report) -> std::io::Result<()> {
    let total = r.checks().count();
    let head = format!(
        "mps validate --{}: {} of {total} checks pass ({}), {:.0} s wall, {} cases at a time (one thread each)",
        r.level,
        total - r.failed(),
        if r.passed() { "all pass" } else { "some FAIL" },
        r.wall_s,
        r.threads
    );
    let mut md = format!(
        "# Validation report\n\n{head}.\n\nA check passes when it meets its tolerance; where the tolerance is looser than the issue's target (a regression bound, marked so), the last column says whether the target itself is met.\n\n"
    );
    md.push_str(&markdown_table(r));
    md.push('\n');
    for c in &r.cases {
        md.push_str(&format!(
            "## {}\n\n{} ({:.0} s wall)\n\n",
            c.case, c.description, c.wall_s
        ));
        for p in &c.plots {
            md.push_str(&format!("![{p}]({p})\n\n"));
        }
    }
    atomic::write_bytes(&out.join("report.md"), md.as_bytes(), false)?;

    let mut html = format!(
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>mps validation</title>\n<style>body{{font-family:sans-serif;margin:2em}} table{{border-collapse:collapse}} td,th{{border:1px solid #999;padding:4px 8px}} .fail{{background:#fbb}} .pass{{background:#cfc}} img{{max-width:100%;border:1px solid #ccc}}</style></head><body>\n<h1>Validation report</h1>\n<p>{}.</p>\n<p>A check passes when it meets its tolerance; where the tolerance is looser than the issue's target (a regression bound), the last column says whether the target itself is met.</p>\n<table><tr><th>case</th><th>check</th><th>measured</th><th>reference</th><th>tolerance</th><th>issue target</th><th>result</th><th>target met</th></tr>\n",
        html_escape(&head)
    );
    for c in r.checks() {
        let class = if c.pass { "pass" } else { "fail" };
        html.push_str(&format!(
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"{class}\">{}</td><td>{}</td></tr>\n",
            html_escape(&c.case),
            html_escape(&c.name),
            html_escape(&c.measured),
            html_escape(&c.reference),
            html_escape(&c.tolerance),
            html_escape(&c.target),
            if c.pass { "pass" } else { "FAIL" },
            if c.target_met { "yes" } else { "no" }
        ));
    }
    html.push_str("</table>\n");
    for c in &r.cases {
        html.push_str(&format!(
            "<h2>{}</h2>\n<p>{} ({:.0} s wall)</p>\n",
            html_escape(&c.case),
            html_escape(&c.description),
            c.wall_s
        ));
        for p in &c.plots {
            html.push_str(&format!(
                "<p><img src=\"{p}\" alt=\"{p}\"><br>{p}</p>\n",
                p = html_escape(p)
            ));
        }
    }
    html.push_str("</body></html>\n");
    atomic::write_bytes(&out.join("report.html"), html.as_bytes(), false)?;
    let json = serde_json::to_string_pretty(r).map_err(std::io::Error::other)?;
    atomic::write_bytes(&out.join("report.json"), json.as_bytes(), false)
}
