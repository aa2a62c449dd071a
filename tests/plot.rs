//! Tests of `impact plot` (figures of results files, overlaying runs) and of the drop progress
//! display (silent when stderr is not a terminal).

mod common;

use impact::output::{ResultsFile, RunMeta};
use impact::plot::{PlotError, PlotOptions, plot_files, read};
use impact::probes::{DropProgress, ProgressTarget};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

fn meta() -> RunMeta {
    RunMeta {
        script_path: "test.impact".into(),
        script_source: "cycle 1".into(),
        seed: 1,
        command_line: "impact run test.impact".into(),
    }
}

use common::serial;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("impact-plot-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A results file shaped like a drop test's: an impact-force history, a record series and
/// per-drop settlement and energy components; `scale` makes two runs differ.
fn drop_run(path: &Path, scale: f64, drops: usize) {
    let mut f = ResultsFile::create(path, &meta()).unwrap();
    let t: Vec<f64> = (0..200).map(|i| i as f64 * 5e-5).collect();
    let force: Vec<f64> = t.iter().map(|t| scale * 1.5e5 * (-((t - 0.004) / 0.001f64).powi(2)).exp()).collect();
    f.append("histories/impact_force/time", &t, "s").unwrap();
    f.append("histories/impact_force/value", &force, "N").unwrap();
    f.append("records/max_overlap", &[1e-4, 2e-4 * scale, 1.5e-4], "m").unwrap();
    let settle: Vec<f64> = (1..=drops).map(|k| scale * 0.03 * (k as f64).ln_1p()).collect();
    f.append("drops/settlement", &settle, "m").unwrap();
    let cn: Vec<f64> = (1..=drops).map(|k| 6.4 + scale * 0.01 * k as f64).collect();
    f.append("drops/coordination_number", &cn, "1").unwrap();
    for (name, share) in [("W_ext", 1.0), ("E_d", 0.6), ("E_f", 0.3)] {
        let e: Vec<f64> = (1..=drops).map(|k| scale * share * 580.0 * k as f64).collect();
        f.append(&format!("drops/energy/{name}"), &e, "J").unwrap();
    }
    f.flush("completed").unwrap();
}

/// Width and height from a PNG's IHDR chunk (PNG spec, sec. 11.2.2), after the 8-byte signature.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
    let be = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    (be(16), be(20))
}

/// Two runs give one PNG + SVG per dataset and a combined energy figure; each SVG names its
/// dataset, its axis with the SI unit, both runs in the legend, and draws both runs' colours.
#[test]
fn two_runs_overlay_in_one_figure_per_dataset() {
    let _serial = serial();
    let dir = scratch("overlay");
    let (a, b) = (dir.join("with_mat.h5"), dir.join("without_mat.h5"));
    drop_run(&a, 1.0, 15);
    drop_run(&b, 1.3, 12);
    let out = dir.join("fig");
    let written = plot_files(&[a.clone(), b.clone()], &PlotOptions { out_dir: out.clone(), only: None }).unwrap();
    let names: Vec<String> = written.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    for stem in [
        "drops-coordination_number",
        "drops-energy",
        "drops-energy-E_d",
        "drops-energy-E_f",
        "drops-energy-W_ext",
        "drops-settlement",
        "histories-impact_force",
        "records-max_overlap",
    ] {
        assert!(names.contains(&format!("{stem}.png")), "{stem}.png missing from {names:?}");
        assert!(names.contains(&format!("{stem}.svg")), "{stem}.svg missing from {names:?}");
    }
    assert_eq!(names.len(), 16, "{names:?}");
    for p in written.iter().filter(|p| p.extension().unwrap() == "png") {
        assert_eq!(png_size(&std::fs::read(p).unwrap()), (1200, 800), "{}", p.display());
    }
    let svg = std::fs::read_to_string(out.join("drops-settlement.svg")).unwrap();
    for text in ["/drops/settlement", "settlement [m]", "drop number [-]", "with_mat", "without_mat"] {
        assert!(svg.contains(text), "settlement SVG lacks `{text}`");
    }
    // The first two palette colours (Okabe-Ito blue and vermillion), one per run.
    assert!(svg.contains("#0072B2") && svg.contains("#D55E00"), "both runs' colours expected");
    let force = std::fs::read_to_string(out.join("histories-impact_force.svg")).unwrap();
    assert!(force.contains("impact_force [N]") && force.contains("time [s]"));
    let cn = std::fs::read_to_string(out.join("drops-coordination_number.svg")).unwrap();
    assert!(cn.contains("coordination_number [-]"), "dimensionless unit shown as [-]");
    let energy = std::fs::read_to_string(out.join("drops-energy.svg")).unwrap();
    for label in ["W_ext (with_mat)", "E_d (without_mat)", "energy [J]"] {
        assert!(energy.contains(label), "combined energy figure lacks `{label}`");
    }
}

/// Figures keep each run's own length and values: 15 and 12 drops, x = 1..=n.
#[test]
fn figures_keep_each_runs_values() {
    let _serial = serial();
    let dir = scratch("values");
    let (a, b) = (dir.join("a.h5"), dir.join("b.h5"));
    drop_run(&a, 1.0, 15);
    drop_run(&b, 1.3, 12);
    let figs = read::figures(&[a, b]).unwrap();
    let s = figs.iter().find(|f| f.key == "drops/settlement").unwrap();
    assert_eq!(s.units, "m");
    assert_eq!(s.curves.len(), 2);
    assert_eq!(s.curves[0].x, (1..=15).map(f64::from).collect::<Vec<_>>());
    assert_eq!(s.curves[1].y.len(), 12);
    assert!((s.curves[1].y[0] - 1.3 * 0.03 * 2f64.ln()).abs() < 1e-15);
    let e = figs.iter().find(|f| f.key == "drops/energy").unwrap();
    assert_eq!(e.curves.len(), 6, "3 components x 2 runs");
}

/// `--only` keeps the matching figures; no match is an error listing what exists.
#[test]
fn only_selects_by_name() {
    let _serial = serial();
    let dir = scratch("only");
    let a = dir.join("run.h5");
    drop_run(&a, 1.0, 3);
    let out = dir.join("fig");
    let opts = |only: &str| PlotOptions { out_dir: out.clone(), only: Some(only.into()) };
    let w = plot_files(std::slice::from_ref(&a), &opts("settlement")).unwrap();
    assert_eq!(w, vec![out.join("drops-settlement.png"), out.join("drops-settlement.svg")]);
    let w = plot_files(std::slice::from_ref(&a), &opts("drops/energy")).unwrap();
    assert_eq!(w.len(), 8, "combined + 3 components: {w:?}");
    let e = plot_files(&[a], &opts("nothing")).unwrap_err();
    assert!(matches!(e, PlotError::NoMatch { .. }));
    assert!(e.to_string().contains("/drops/settlement"), "{e}");
}

/// Bad input is an error naming the file and the problem, never a panic.
#[test]
fn bad_input_is_a_clear_error() {
    let _serial = serial();
    let dir = scratch("bad");
    let out = PlotOptions { out_dir: dir.join("fig"), only: None };

    let missing = dir.join("missing.h5");
    let e = plot_files(std::slice::from_ref(&missing), &out).unwrap_err();
    assert!(matches!(e, PlotError::NotFound { .. }) && e.to_string().contains("missing.h5"), "{e}");

    let text = dir.join("notes.h5");
    std::fs::write(&text, "not an HDF5 file").unwrap();
    let e = plot_files(std::slice::from_ref(&text), &out).unwrap_err();
    assert!(matches!(e, PlotError::Open { .. }) && e.to_string().contains("notes.h5"), "{e}");

    let empty = dir.join("empty.h5");
    ResultsFile::create(&empty, &meta()).unwrap().flush("completed").unwrap();
    let e = plot_files(std::slice::from_ref(&empty), &out).unwrap_err();
    assert!(matches!(e, PlotError::NoDatasets { .. }), "{e}");

    let uneven = dir.join("uneven.h5");
    let mut f = ResultsFile::create(&uneven, &meta()).unwrap();
    f.append("histories/ke/time", &[0.0, 1.0, 2.0], "s").unwrap();
    f.append("histories/ke/value", &[0.0, 1.0], "J").unwrap();
    f.flush("completed").unwrap();
    drop(f);
    let e = plot_files(std::slice::from_ref(&uneven), &out).unwrap_err();
    match &e {
        PlotError::LengthMismatch { time: 3, value: 2, history, .. } => assert_eq!(history, "/histories/ke"),
        other => panic!("expected a length mismatch, got {other:?}"),
    }

    let matrix = dir.join("matrix.h5");
    let mut f = ResultsFile::create(&matrix, &meta()).unwrap();
    f.write_matrix("records/positions", &[0.0; 6], 3, "m").unwrap();
    f.flush("completed").unwrap();
    drop(f);
    let e = plot_files(std::slice::from_ref(&matrix), &out).unwrap_err();
    assert!(matches!(e, PlotError::NotSeries { .. }) && e.to_string().contains("[2, 3]"), "{e}");

    let (m, mm) = (dir.join("m.h5"), dir.join("mm.h5"));
    for (p, u) in [(&m, "m"), (&mm, "mm")] {
        let mut f = ResultsFile::create(p, &meta()).unwrap();
        f.append("drops/settlement", &[1.0, 2.0], u).unwrap();
        f.flush("completed").unwrap();
    }
    let e = plot_files(&[m, mm], &out).unwrap_err();
    assert!(matches!(e, PlotError::UnitsDiffer { .. }) && e.to_string().contains("[mm]"), "{e}");
}

/// The CLI: `impact plot A B -o DIR` exits 0 and writes figures; bad input exits 1 with an
/// `error:` line and no panic.
#[test]
fn cli_plot() {
    let _serial = serial();
    let dir = scratch("cli");
    let (a, b) = (dir.join("with_mat.h5"), dir.join("without_mat.h5"));
    drop_run(&a, 1.0, 4);
    drop_run(&b, 1.2, 4);
    let out = dir.join("fig");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_impact"))
        .arg("plot")
        .args([&a, &b])
        .arg("-o")
        .arg(&out)
        .args(["--only", "settlement"])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(out.join("drops-settlement.png").is_file() && out.join("drops-settlement.svg").is_file());

    let bad = dir.join("bad.h5");
    std::fs::write(&bad, [0u8; 64]).unwrap();
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_impact"))
        .arg("plot")
        .arg(&bad)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{err}");
    assert!(err.contains("error: cannot open") && err.contains("bad.h5") && !err.contains("panicked"), "{err}");
}

/// Without a usable font the CLI stops before writing anything, naming the font, the Debian
/// package and where it looked; a file that is not a font is named as such.
#[test]
fn missing_font_is_a_clear_error() {
    let _serial = serial();
    let dir = scratch("font");
    let a = dir.join("run.h5");
    drop_run(&a, 1.0, 2);
    let out = dir.join("fig");
    let plot = |font: &Path| {
        std::process::Command::new(env!("CARGO_BIN_EXE_impact"))
            .arg("plot")
            .arg(&a)
            .arg("-o")
            .arg(&out)
            .env("IMPACT_FONT", font)
            .output()
            .unwrap()
    };
    let run = plot(&dir.join("no-such-font.ttf"));
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{err}");
    for want in ["DejaVu Sans", "fonts-dejavu-core", "no-such-font.ttf"] {
        assert!(err.contains(want), "error lacks `{want}`: {err}");
    }
    assert!(!out.exists(), "nothing may be written without a font");
    let not_font = dir.join("text.ttf");
    std::fs::write(&not_font, "plain text").unwrap();
    let run = plot(&not_font);
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.code() == Some(1) && err.contains("text.ttf") && err.contains("not a TrueType"), "{err}");
}

/// Set in the child process of `progress_is_silent_when_stderr_is_not_a_terminal`.
const CHILD: &str = "IMPACT_PROGRESS_TEST_CHILD";

/// Runs this test binary again with stderr and stdout piped (not terminals): the child drives a
/// 3-drop progress display through its whole API, and its stderr must stay empty.
#[test]
fn progress_is_silent_when_stderr_is_not_a_terminal() {
    if std::env::var_os(CHILD).is_some() {
        let mut p = DropProgress::new(3);
        assert!(!p.is_visible(), "progress must hide itself when stderr is not a terminal");
        for k in 1..=3 {
            p.start_drop(k);
            for i in 0..50 {
                p.set_sim_time(k as f64 * 0.1 + i as f64 * 1e-3);
            }
            std::thread::sleep(std::time::Duration::from_millis(60));
            p.end_drop();
        }
        p.finish();
        return;
    }
    let _serial = serial();
    let me = std::env::current_exe().unwrap();
    let out = std::process::Command::new(me)
        .args(["progress_is_silent_when_stderr_is_not_a_terminal", "--exact", "--nocapture", "--test-threads=1"])
        .env(CHILD, "1")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success() && stdout.contains("1 passed"), "child failed: {stdout}");
    assert!(out.stderr.is_empty(), "stderr not empty: {:?}", String::from_utf8_lossy(&out.stderr));
}

/// A terminal that records what is written to it.
#[derive(Debug, Clone, Default)]
struct Recorder(Arc<Mutex<String>>);

impl indicatif::TermLike for Recorder {
    fn width(&self) -> u16 {
        120
    }
    fn move_cursor_up(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_down(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_right(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_left(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn write_line(&self, s: &str) -> std::io::Result<()> {
        self.0.lock().unwrap().push_str(&format!("{s}\n"));
        Ok(())
    }
    fn write_str(&self, s: &str) -> std::io::Result<()> {
        self.0.lock().unwrap().push_str(s);
        Ok(())
    }
    fn clear_line(&self) -> std::io::Result<()> {
        Ok(())
    }
    fn flush(&self) -> std::io::Result<()> {
        Ok(())
    }
}

/// On a terminal the line shows the drop, the total, the simulated time and the time left.
#[test]
fn progress_shows_drop_time_and_estimate_on_a_terminal() {
    let rec = Recorder::default();
    let target = indicatif::ProgressDrawTarget::term_like(Box::new(rec.clone()));
    let mut p = DropProgress::with_target(15, ProgressTarget::Draw(target));
    assert!(p.is_visible());
    p.start_drop(3);
    p.set_sim_time(0.125);
    p.end_drop();
    p.finish();
    let text = rec.0.lock().unwrap().clone();
    for want in ["drop 3 of 15", "simulated 0.1250 s", "left"] {
        assert!(text.contains(want), "progress lacks `{want}`: {text:?}");
    }
}

/// Text contents of an SVG's `<text>` elements (plotters writes the text on the next line).
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| t.split_once('>'))
        .map(|(_, rest)| rest.split("</text>").next().unwrap_or("").trim().to_string())
        .collect()
}

/// Tick labels of a tiny flat series (one settlement of 1.967e-5 m) are all distinct, and the
/// record axis shows whole numbers: a regression for labels that read `2.1e-5` twice and `1.0`.
#[test]
fn tick_labels_are_distinct_and_whole_numbers_on_index_axes() {
    let _serial = serial();
    let dir = scratch("ticks");
    let a = dir.join("oed.h5");
    let mut f = ResultsFile::create(&a, &meta()).unwrap();
    f.append("records/settlement", &[1.967e-5], "m").unwrap();
    f.flush("completed").unwrap();
    drop(f);
    let out = dir.join("fig");
    plot_files(&[a], &PlotOptions { out_dir: out.clone(), only: None }).unwrap();
    let texts = svg_texts(&std::fs::read_to_string(out.join("records-settlement.svg")).unwrap());
    let y: Vec<&String> = texts.iter().filter(|t| t.contains("e-5")).collect();
    assert!(y.len() >= 4, "{texts:?}");
    let mut unique = y.clone();
    unique.dedup();
    assert_eq!(unique.len(), y.len(), "repeated tick labels: {y:?}");
    assert!(texts.iter().any(|t| t == "1") && !texts.iter().any(|t| t == "1.0"), "{texts:?}");
}

/// The paper's Fig. 11 view: the impact force of drop 8 (or the last drop) against the time
/// since its release, from `/drops/start_time`, `/drops/duration` and the force history of all
/// drops. Three drops of a unit-height pulse at 1, 2, 3 s with peaks 1, 2, 3 kN: the figure holds
/// drop 3's samples only, starting after 0 s, peaking at 3 kN.
#[test]
fn one_drop_force_figure_cuts_the_last_drop() {
    let _serial = serial();
    let dir = scratch("onedrop");
    let a = dir.join("drops.h5");
    let mut f = ResultsFile::create(&a, &meta()).unwrap();
    let mut t = Vec::new();
    let mut v = Vec::new();
    for k in 1..=3 {
        for i in 1..=100 {
            t.push(k as f64 + i as f64 * 0.005);
            v.push(1e3 * k as f64 * (std::f64::consts::PI * i as f64 / 100.0).sin());
        }
    }
    f.append("histories/impact_force/time", &t, "s").unwrap();
    f.append("histories/impact_force/value", &v, "N").unwrap();
    f.append("drops/start_time", &[1.0, 2.0, 3.0], "s").unwrap();
    f.append("drops/duration", &[0.5, 0.5, 0.5], "s").unwrap();
    f.flush("completed").unwrap();
    drop(f);
    let figs = read::figures(&[a]).unwrap();
    let fig = figs.iter().find(|f| f.key == read::KEY_DROP_FORCE).expect("the one-drop figure");
    assert_eq!(fig.units, "N");
    let c = &fig.curves[0];
    assert!(c.label.contains("drop 3"), "{}", c.label);
    assert_eq!(c.x.len(), 100);
    assert!(c.x[0] > 0.0 && c.x[99] <= 0.5 + 1e-9);
    let peak = c.y.iter().copied().fold(0.0, f64::max);
    assert!((peak - 3e3).abs() < 1.0, "{peak}");
}
