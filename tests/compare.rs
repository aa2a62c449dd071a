//! Tests of `impact compare`: runs' `/drops/` beside a reference table. The expected gaps and
//! mat effects are computed by hand from the synthetic runs below and the paper's values in
//! tests/fixtures/compare_reference.csv (a subset of ../shared/reference/paper-values.csv).

mod common;

use impact::compare::{
    CompareError, CompareOptions, Compared, Entry, Judge, Report, Side, compare, csv_table, markdown,
};
use impact::output::{ResultsFile, RunMeta};
use std::path::{Path, PathBuf};
use std::process::Command;

const FIXTURE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/compare_reference.csv");

use common::serial;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("impact-compare-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A drop test's `/drops/`, `drops` drops from `height` [m]. With the mat (`mat`) or without:
/// S_v 50 / 60 mm at drop 15 (linear in the drop), circumference change 4 / 5 mm a drop, peak
/// force 150 / 170 kN plus 1 kN a drop, pulse width 2.5 ms, F_max 700 / 1000 N at drop 1,
/// E_d 30 / 10 J a drop.
fn drop_run(path: &Path, mat: bool, drops: usize, height: f64) {
    let meta = RunMeta {
        script_path: "test.impact".into(),
        script_source: String::new(),
        seed: 1,
        command_line: String::new(),
    };
    let mut f = ResultsFile::create(path, &meta).unwrap();
    let per_drop = |f: &dyn Fn(f64) -> f64| (1..=drops).map(|k| f(k as f64)).collect::<Vec<f64>>();
    let (s15, dl, p0, fmax, ed) =
        if mat { (0.050, 0.004, 150e3, 700.0, 30.0) } else { (0.060, 0.005, 170e3, 1000.0, 10.0) };
    f.append("drops/height", &per_drop(&|_| height), "m").unwrap();
    f.append("drops/settlement", &per_drop(&|k| s15 * k / 15.0), "m").unwrap();
    f.append("drops/circumference_change", &per_drop(&|k| dl * k), "m").unwrap();
    f.append("drops/peak_impact_force", &per_drop(&|k| p0 + 1e3 * k), "N").unwrap();
    f.append("drops/pulse_width", &per_drop(&|_| 2.5e-3), "s").unwrap();
    f.append("drops/max_contact_force", &per_drop(&|k| fmax + 10.0 * (k - 1.0)), "N").unwrap();
    f.append("drops/broken_bonds", &per_drop(&|k| 10.0 * k), "1").unwrap();
    f.append("drops/coordination_number", &per_drop(&|_| 3.5), "1").unwrap();
    f.append("drops/energy/E_d", &per_drop(&|_| ed), "J").unwrap();
    f.flush("completed").unwrap();
}

fn pair(dir: &Path, drops_with: usize) -> CompareOptions {
    let (w, wo) = (dir.join("with.h5"), dir.join("without.h5"));
    drop_run(&w, true, drops_with, 0.15);
    drop_run(&wo, false, 15, 0.15);
    CompareOptions { with_mat: Some(w), without_mat: Some(wo), reference: FIXTURE.into(), tolerance: 0.25 }
}

fn row<'a>(report: &'a Report, quantity: &str) -> &'a Compared {
    report.compared().find(|c| c.row.quantity == quantity).unwrap_or_else(|| panic!("{quantity} not compared"))
}

fn skipped<'a>(report: &'a Report, quantity: &str) -> &'a str {
    report
        .entries
        .iter()
        .find_map(|e| match e {
            Entry::Skipped { row, reason } if row.quantity == quantity => Some(reason.as_str()),
            _ => None,
        })
        .unwrap_or_else(|| panic!("{quantity} not skipped"))
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(1.0)
}

/// Our values of a row, with and without the mat, to 1e-9.
fn assert_ours(c: &Compared, expected: [Option<f64>; 2]) {
    let same = |a: Option<f64>, b: Option<f64>| match (a, b) {
        (Some(a), Some(b)) => close(a, b),
        (None, None) => true,
        _ => false,
    };
    assert!(same(c.ours[0], expected[0]) && same(c.ours[1], expected[1]), "{}: {:?}", c.row.quantity, c.ours);
}

#[test]
fn gaps_and_mat_effects_are_the_hand_computed_ones() {
    let _guard = serial();
    let report = compare(&pair(&scratch("hand"), 15)).unwrap();

    // S_v at drop 15: 50 / 60 mm against 65.18 / 74.23 mm.
    let s = row(&report, "settlement S_v at drop 15");
    assert_ours(s, [Some(50.0), Some(60.0)]);
    assert!(close(s.gap(Side::WithMat).unwrap(), (50.0 - 65.18) / 65.18));
    assert!(close(s.gap(Side::WithoutMat).unwrap(), (60.0 - 74.23) / 74.23));
    let (p, o) = s.mat_effect().unwrap();
    assert!(close(p, (65.18 - 74.23) / 74.23) && close(o, -10.0 / 60.0));

    // L_d at drop 5 (circumference change): 20 / 25 mm.
    let l = row(&report, "lateral displacement L_d at drop 5");
    assert_ours(l, [Some(20.0), Some(25.0)]);

    // The mat's reduction of L_d at drop 10: 100 (50 - 40) / 50 = 20% against 15%; no effect of its own.
    let r = row(&report, "lateral displacement reduction at drop 10");
    assert!(close(r.ours[0].unwrap(), 20.0) && r.ours[1].is_none() && r.mat_effect().is_none());
    assert!(close(r.gap(Side::WithMat).unwrap(), 5.0 / 15.0));

    // P1 at drop 8: 158 / 178 kN; its duration is twice the 2.5 ms half-height width.
    assert_ours(row(&report, "peak impact force P1"), [Some(158.0), Some(178.0)]);
    assert_ours(row(&report, "P1 duration"), [None, Some(5.0)]);

    // Fig. 18's damping energy, summed over the 15 drops: 450 / 150 J.
    assert_ours(row(&report, "damping energy E_d"), [Some(450.0), Some(150.0)]);

    // Rows the runs cannot answer, and why.
    assert!(
        skipped(&report, "broken bonds at drop 15")
            .contains("dropped from 150.0 mm; the reference is at h_d = 200.0 mm")
    );
    assert!(skipped(&report, "coordination number C_n").contains("h_d = 100.0 or 200.0 mm"));
    assert!(skipped(&report, "max contact force F_max range over drops").contains("a range"));
    assert!(skipped(&report, "number of grains").contains("no rule"));
    assert!(skipped(&report, "mat static bedding modulus C_stat").contains("material property"));

    // 12 values: within 25% are S_v (2), P1 with the mat, F_max with the mat and E_d (2).
    // Effects: S_v, L_d, P1, F_max, E_d all of the paper's sign; L_d's (-20% against -25%) and
    // E_d's (+200% against +205.8%) within 25% of it.
    let m = report.summary();
    assert_eq!((m.values, m.values_within), (12, 6));
    assert_eq!((m.effects, m.effects_signed, m.effects_within), (5, 5, 2));
    let gaps = [
        15.18 / 65.18,
        14.23 / 74.23,
        10.6 / 30.6,
        15.8 / 40.8,
        5.0 / 15.0,
        0.0,
        69.0 / 247.0,
        0.5,
        25.0 / 675.0,
        219.0 / 781.0,
        25.0 / 425.0,
        11.0 / 139.0,
    ];
    assert!(close(m.mean_gap, gaps.iter().sum::<f64>() / 12.0), "{}", m.mean_gap);

    // The effects' relative gaps |ours - paper| / |paper|, from the values above: S_v, L_d, P1,
    // F_max, E_d; the score of both is the mean over the 12 values and the 5 effects.
    let effect = |w: f64, wo: f64| (w - wo) / wo;
    let effect_gap = |(pw, pwo): (f64, f64), (ow, owo): (f64, f64)| {
        let p = effect(pw, pwo);
        (effect(ow, owo) - p).abs() / p.abs()
    };
    let effect_gaps = [
        effect_gap((65.18, 74.23), (50.0, 60.0)),
        effect_gap((30.6, 40.8), (20.0, 25.0)),
        effect_gap((158.0, 247.0), (158.0, 178.0)),
        effect_gap((675.0, 781.0), (700.0, 1000.0)),
        effect_gap((425.0, 139.0), (450.0, 150.0)),
    ];
    assert_eq!(m.effect_gaps, 5);
    let mean_effect = effect_gaps.iter().sum::<f64>() / 5.0;
    assert!(close(m.mean_effect_gap, mean_effect), "{}", m.mean_effect_gap);
    let all = (gaps.iter().sum::<f64>() + effect_gaps.iter().sum::<f64>()) / 17.0;
    assert!(close(m.score(Judge::All), all) && m.score(Judge::Values) == m.mean_gap);
    assert!(m.score(Judge::Effects) == m.mean_effect_gap);
}

#[test]
fn a_run_short_of_drops_compares_what_it_has() {
    let _guard = serial();
    let report = compare(&pair(&scratch("short"), 6)).unwrap();
    let s = row(&report, "settlement S_v at drop 15");
    assert_ours(s, [None, Some(60.0)]);
    assert!(s.why_not[0].as_deref().unwrap().contains("has 6 of the 15 drops"), "{:?}", s.why_not);
    // The reduction needs both runs' drop 10.
    assert!(skipped(&report, "lateral displacement reduction at drop 10").contains("has 6 of the 10 drops"));
    // Drop 5 and drop 1 are there.
    assert!(row(&report, "lateral displacement L_d at drop 5").ours.iter().all(Option::is_some));
}

#[test]
fn the_markdown_and_csv_tables() {
    let _guard = serial();
    let dir = scratch("tables");
    let report = compare(&pair(&dir, 15)).unwrap();
    let dir_text = dir.display().to_string();
    let clean = |s: String| s.replace(&dir_text, "DIR").replace(FIXTURE, "FIXTURE");
    insta::assert_snapshot!("markdown", clean(markdown(&report)));
    insta::assert_snapshot!("csv", clean(csv_table(&report)));
}

#[test]
fn bad_input_is_a_clear_error() {
    let _guard = serial();
    let dir = scratch("errors");
    let clean = |e: CompareError| e.to_string().replace(&dir.display().to_string(), "DIR").replace(FIXTURE, "FIXTURE");
    let base = CompareOptions { with_mat: None, without_mat: None, reference: FIXTURE.into(), tolerance: 0.25 };
    insta::assert_snapshot!("no_runs", clean(compare(&base).unwrap_err()));

    let run = dir.join("run.h5");
    drop_run(&run, true, 2, 0.15);
    let with = |reference: PathBuf| CompareOptions { with_mat: Some(run.clone()), reference, ..base.clone() };
    insta::assert_snapshot!("missing_reference", clean(compare(&with(dir.join("none.csv"))).unwrap_err()));

    std::fs::write(dir.join("cols.csv"), "quantity,value\nS_v,3\n").unwrap();
    insta::assert_snapshot!("missing_columns", clean(compare(&with(dir.join("cols.csv"))).unwrap_err()));

    let negative = CompareOptions { tolerance: -0.1, ..with(FIXTURE.into()) };
    insta::assert_snapshot!("negative_tolerance", clean(compare(&negative).unwrap_err()));

    let empty = dir.join("empty.h5");
    let meta =
        RunMeta { script_path: String::new(), script_source: String::new(), seed: 0, command_line: String::new() };
    ResultsFile::create(&empty, &meta).unwrap().flush("completed").unwrap();
    let no_drops = CompareOptions { with_mat: Some(empty), ..base.clone() };
    insta::assert_snapshot!("no_drops", clean(compare(&no_drops).unwrap_err()));

    let missing = CompareOptions { without_mat: Some(dir.join("gone.h5")), ..base };
    insta::assert_snapshot!("missing_run", clean(compare(&missing).unwrap_err()));
}

/// Every row of the paper's table is either answered by a rule or named as unanswerable with
/// a reason: a new row in paper-values.csv shows up here.
#[test]
fn every_paper_value_has_a_rule_or_a_reason() {
    let _guard = serial();
    let shared =
        std::env::var("IMPACT_SHARED_DIR").unwrap_or_else(|_| concat!(env!("CARGO_MANIFEST_DIR"), "/../shared").into());
    let paper = Path::new(&shared).join("reference/paper-values.csv");
    if !paper.exists() {
        eprintln!("SKIP: {} not found (set IMPACT_SHARED_DIR)", paper.display());
        return;
    }
    let dir = scratch("paper");
    let opts = CompareOptions { reference: paper, ..pair(&dir, 15) };
    let report = compare(&opts).unwrap();
    let unknown: Vec<String> = report
        .entries
        .iter()
        .filter_map(|e| match e {
            Entry::Skipped { row, reason } if reason.contains("no rule") || reason.contains("the rule gives") => {
                Some(format!("{} ({reason})", row.quantity))
            }
            _ => None,
        })
        .collect();
    assert!(unknown.is_empty(), "rows without a rule: {unknown:?}");
    assert!(report.entries.len() >= 30, "{} rows", report.entries.len());
}

#[test]
fn cli_compare_prints_csv() {
    let _guard = serial();
    let dir = scratch("cli");
    let opts = pair(&dir, 15);
    let out = Command::new(env!("CARGO_BIN_EXE_impact"))
        .args(["compare", "--format", "csv", "--reference", FIXTURE, "--with-mat"])
        .arg(opts.with_mat.as_ref().unwrap())
        .arg("--without-mat")
        .arg(opts.without_mat.as_ref().unwrap())
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.starts_with("quantity,condition,unit,reference_with_mat"), "{text}");
    assert!(text.contains("settlement S_v at drop 15,h_d=150 mm,mm,65.18,74.23,50,"), "{text}");

    let bad = Command::new(env!("CARGO_BIN_EXE_impact"))
        .args(["compare", "--reference", "/nonexistent.csv", "--with-mat"])
        .arg(opts.with_mat.as_ref().unwrap())
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("cannot read the reference table /nonexistent.csv"));
}

/// A row may name a dataset itself, in any unit of its dimension: measured data of any run.
#[test]
fn rows_naming_a_dataset_convert_their_unit() {
    let _guard = serial();
    let dir = scratch("generic");
    let run = dir.join("run.h5");
    drop_run(&run, true, 3, 0.15);
    let csv = "quantity,condition,with_mat,without_mat,unit\n\
               /drops/settlement at drop 3,,12,,mm\n\
               /drops/peak_impact_force max to drop 3,,0.15,,MN\n\
               /drops/energy/E_d sum to drop 3,,100,,J\n\
               /drops/settlement at drop 3,,12,,kN\n\
               /drops/settlement at drop 3,,12,,furlong\n\
               /drops/settlement after drop 3,,12,,mm\n";
    std::fs::write(dir.join("measured.csv"), csv).unwrap();
    let opts =
        CompareOptions { with_mat: Some(run), without_mat: None, reference: dir.join("measured.csv"), tolerance: 0.25 };
    let report = compare(&opts).unwrap();
    let compared: Vec<&Compared> = report.compared().collect();
    // S_v at drop 3: 50 mm x 3 / 15 = 10 mm; the largest peak 153 kN = 0.153 MN; E_d 3 x 30 J.
    assert_eq!(compared.len(), 3);
    assert_ours(compared[0], [Some(10.0), None]);
    assert_ours(compared[1], [Some(0.153), None]);
    assert_ours(compared[2], [Some(90.0), None]);
    let reasons: Vec<&str> = report
        .entries
        .iter()
        .filter_map(|e| match e {
            Entry::Skipped { reason, .. } => Some(reason.as_str()),
            Entry::Compared(_) => None,
        })
        .collect();
    assert_eq!(reasons.len(), 3, "{reasons:?}");
    assert!(
        reasons[0].contains("/drops/settlement of") && reasons[0].contains("is in [m], not a force"),
        "{}",
        reasons[0]
    );
    assert!(reasons[1].contains("`furlong` is not a unit"), "{}", reasons[1]);
    assert!(reasons[2].contains("no rule maps this quantity"), "{}", reasons[2]);
}
