//! A comparison as text: a Markdown table for docs/validation.md and terminals, and CSV for
//! scripts (one row per reference row, empty cells where there is no value).

use super::{Entry, Report, Side};
use std::fmt::Write as _;

/// A number with four significant digits (`65.18`, `1429`, `0.06000`), as a reader compares it.
pub fn number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = 3 - v.abs().log10().floor() as i64;
    format!("{v:.*}", digits.clamp(0, 6) as usize)
}

fn percent(f: f64) -> String {
    format!("{:+.1}%", 100.0 * f)
}

fn pair(a: Option<String>, b: Option<String>) -> String {
    let dash = || "-".to_string();
    format!("{} / {}", a.unwrap_or_else(dash), b.unwrap_or_else(dash))
}

fn both<T>(f: impl Fn(Side) -> Option<T>, show: impl Fn(T) -> String) -> String {
    pair(f(Side::WithMat).map(&show), f(Side::WithoutMat).map(&show))
}

/// The report as Markdown: the runs, one table row per compared reference row, the summary,
/// and the rows not compared with their reasons.
pub fn markdown(report: &Report) -> String {
    let tol = report.tolerance;
    let tol_pct = format!("{}", (1e4 * tol).round() / 100.0);
    let mut s = format!("Reference: {}\n", report.reference.display());
    for (side, run) in Side::BOTH.iter().zip(&report.runs) {
        let name = match side {
            Side::WithMat => "with the mat",
            Side::WithoutMat => "without the mat",
        };
        match run {
            Some(r) => {
                let heights = r.heights().map(|h| {
                    let mut mm: Vec<String> = h.iter().map(|v| number(v * 1e3)).collect();
                    mm.dedup();
                    format!(", h_d {} mm", mm.join(", "))
                });
                let _ = writeln!(
                    s,
                    "Run {name}: {} ({} drops{})",
                    r.path.display(),
                    r.drops(),
                    heights.unwrap_or_default()
                );
            }
            None => {
                let _ = writeln!(s, "Run {name}: none");
            }
        }
    }
    let _ = write!(
        s,
        "\n| quantity | condition | unit | reference with / without | ours with / without | gap | within {tol_pct}% | mat's effect: reference / ours |\n|---|---|---|---|---|---|---|---|\n"
    );
    for c in report.compared() {
        let within = both(|side| c.gap(side), |g| if g.abs() <= tol { "yes".into() } else { "no".into() });
        let effect = match c.mat_effect() {
            Some((p, o)) => {
                let sign = if p.signum() == o.signum() && o != 0.0 { "sign right" } else { "**sign wrong**" };
                let size = if (o - p).abs() <= tol * p.abs() { ", size right" } else { "" };
                format!("{} / {} ({sign}{size})", percent(p), percent(o))
            }
            None => "-".into(),
        };
        let note = if c.answer.note.is_empty() { String::new() } else { format!(" ({})", c.answer.note) };
        let _ = writeln!(
            s,
            "| {}{note} | {} | {} | {} | {} | {} | {within} | {effect} |",
            c.row.quantity,
            c.row.condition,
            c.row.unit,
            both(|side| c.paper[side as usize], number),
            both(|side| c.ours[side as usize], number),
            both(|side| c.gap(side), percent),
        );
    }
    let m = report.summary();
    let _ = write!(
        s,
        "\n{} of {} values within {tol_pct}% of the reference (mean |gap| {}); the mat's effect: {} of {} with the reference's sign, {} of {} within {tol_pct}% of it{}.\n",
        m.values_within,
        m.values,
        percent(m.mean_gap).trim_start_matches('+'),
        m.effects_signed,
        m.effects,
        m.effects_within,
        m.effects,
        if m.effect_gaps > 0 {
            format!(" (mean |gap| {})", percent(m.mean_effect_gap).trim_start_matches('+'))
        } else {
            String::new()
        },
    );
    let partial: Vec<String> = report
        .compared()
        .flat_map(|c| c.why_not.iter().flatten().map(move |why| format!("- {}: {why}", titled(&c.row))))
        .collect();
    let skipped: Vec<String> = report
        .entries
        .iter()
        .filter_map(|e| match e {
            Entry::Skipped { row, reason } => Some(format!("- {}: {reason}", titled(row))),
            Entry::Compared(_) => None,
        })
        .collect();
    if !partial.is_empty() || !skipped.is_empty() {
        s.push_str("\nNot compared:\n");
        for line in partial.iter().chain(&skipped) {
            s.push_str(line);
            s.push('\n');
        }
    }
    s
}

/// A row's quantity and, when it has one, its condition.
fn titled(row: &super::Row) -> String {
    if row.condition.is_empty() { row.quantity.clone() } else { format!("{} ({})", row.quantity, row.condition) }
}

/// The report as CSV: every reference row, its values, gaps and effect (fractions, not percent),
/// and `status` (`compared`, `partial: WHY` or `skipped: WHY`).
pub fn csv_table(report: &Report) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let header = [
        "quantity",
        "condition",
        "unit",
        "reference_with_mat",
        "reference_without_mat",
        "ours_with_mat",
        "ours_without_mat",
        "gap_with_mat",
        "gap_without_mat",
        "effect_reference",
        "effect_ours",
        "status",
    ];
    let opt = |v: Option<f64>| v.map(|v| format!("{v}")).unwrap_or_default();
    let mut rows: Vec<Vec<String>> = vec![header.map(str::to_string).to_vec()];
    for e in &report.entries {
        rows.push(match e {
            Entry::Compared(c) => {
                let effect = c.mat_effect();
                let why: Vec<&str> = c.why_not.iter().flatten().map(String::as_str).collect();
                let status =
                    if why.is_empty() { "compared".to_string() } else { format!("partial: {}", why.join("; ")) };
                vec![
                    c.row.quantity.clone(),
                    c.row.condition.clone(),
                    c.row.unit.clone(),
                    opt(c.paper[0]),
                    opt(c.paper[1]),
                    opt(c.ours[0]),
                    opt(c.ours[1]),
                    opt(c.gap(Side::WithMat)),
                    opt(c.gap(Side::WithoutMat)),
                    opt(effect.map(|e| e.0)),
                    opt(effect.map(|e| e.1)),
                    status,
                ]
            }
            Entry::Skipped { row, reason } => {
                let mut r = vec![row.quantity.clone(), row.condition.clone(), row.unit.clone()];
                r.extend(std::iter::repeat_n(String::new(), 8));
                r.push(format!("skipped: {reason}"));
                r
            }
        });
    }
    for r in rows {
        // Writing into a Vec cannot fail.
        let _ = w.write_record(&r);
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::number;

    #[test]
    fn numbers_keep_four_significant_digits() {
        assert_eq!(number(65.18), "65.18");
        assert_eq!(number(1429.0), "1429");
        assert_eq!(number(177_312.0), "177312");
        assert_eq!(number(0.06), "0.06000");
        assert_eq!(number(6.62), "6.620");
        assert_eq!(number(0.0), "0");
    }
}
