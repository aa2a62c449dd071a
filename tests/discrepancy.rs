//! Tests of `impact discrepancy` on a model whose answer is known by hand: a 1 kg hammer
//! dropped from 50 mm onto a linear face over a heavy plate (tests/drops.rs's scene). Its peak
//! force is m g + sqrt((m g)^2 + k m v^2) (energy balance of a mass on a spring under gravity,
//! v = sqrt(2 g h), k the material mix 2 k1 k2 / (k1 + k2) of face and plate). The "measured"
//! reference is that formula for a 2e4 N/m face; the model starts with a 5e3 N/m face, and the
//! search must name the stiffer face, not the heavier hammer, as the missing effect.

use impact::discrepancy::{DiscrepancyOptions, Effect, Judge, markdown, search};

mod common;

use common::FACE_OBJ;

const G: f64 = 9.81;

/// tests/common's hammer scene with the face stiffness and the hammer mass as parameters
/// (1000 kg plate on a 1e9 N/m floor, undamped), one drop from 50 mm for 30 ms sampled at 1 MHz.
fn scene() -> String {
    "param face_kn = 5e3 N/m\nparam hammer_kg = 1 kg\n".to_string()
        + &common::hammer_scene(1e9, 1000.0, "hammer_kg", "face_kn", 0.0)
        + "drop hammer hammer plate plate height 50 mm time 30 ms rate 1e6 Hz\n"
}

/// The analytic peak force [N] of a hammer of `m` kg on a face of `face_kn` N/m over the plate.
fn peak(m: f64, face_kn: f64) -> f64 {
    let k = 2.0 * face_kn * 1e9 / (face_kn + 1e9);
    let v2 = 2.0 * G * 0.05;
    m * G + ((m * G).powi(2) + k * m * v2).sqrt()
}

/// The search of the tests: the scripts `[with, without]` in `dir` ("" for none), its
/// measured.csv, the effects, 3 rounds at one thread, judged by values and effects.
fn options(dir: &std::path::Path, scripts: [&str; 2], effects: [&str; 2]) -> DiscrepancyOptions {
    let script = |name: &str| (!name.is_empty()).then(|| dir.join(name));
    DiscrepancyOptions {
        with_mat: script(scripts[0]),
        without_mat: script(scripts[1]),
        reference: dir.join("measured.csv"),
        tolerance: 0.25,
        judge: Judge::All,
        base: Vec::new(),
        effects: effects.iter().map(|e| Effect::parse(e).unwrap()).collect(),
        rounds: 3,
        out_dir: dir.join("runs"),
        threads: Some(1),
    }
}

#[test]
fn the_search_names_the_planted_effect_and_the_gap_shrinks() {
    let dir = std::env::temp_dir().join(format!("impact-discrepancy-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("face.obj"), FACE_OBJ).unwrap();
    std::fs::write(dir.join("model.impact"), scene()).unwrap();
    let measured = peak(1.0, 2e4);
    // The same value twice, in N and in kN: the row's unit is converted.
    let csv = format!(
        "quantity,condition,with_mat,without_mat,unit\n\
         /drops/peak_impact_force at drop 1,,{measured},,N\n\
         /drops/peak_impact_force at drop 1,,{},,kN\n",
        measured / 1e3
    );
    std::fs::write(dir.join("measured.csv"), csv).unwrap();
    let opts = options(&dir, ["model.impact", ""], ["heavier hammer: hammer_kg=2 kg", "stiffer face: face_kn=2e4 N/m"]);
    let outcome = search(&opts, &mut |_| {}).unwrap();
    let gap = |f: f64| (f - measured).abs() / measured;

    let base = outcome.base.summary().unwrap();
    assert_eq!(base.values, 2);
    assert!((base.mean_gap - gap(peak(1.0, 5e3))).abs() < 0.01, "base gap {}", base.mean_gap);

    // Round 1: both tried; the stiffer face closes the gap (to the engine's 1% against the
    // formula), the heavier hammer only part of it.
    let r1 = &outcome.rounds[0];
    let by_name = |name: &str| r1.trials.iter().find(|t| t.effects.last().map(String::as_str) == Some(name)).unwrap();
    let hammer = by_name("heavier hammer").summary().unwrap().mean_gap;
    let face = by_name("stiffer face").summary().unwrap().mean_gap;
    assert!((hammer - gap(peak(2.0, 5e3))).abs() < 0.01, "heavier hammer gap {hammer}");
    assert!(face < 0.01, "stiffer face gap {face}");
    assert_eq!(r1.trials[r1.adopted.unwrap()].effects, ["stiffer face"]);

    // Round 2: the heavier hammer on top of the stiffer face widens the gap again: not adopted.
    assert_eq!(outcome.rounds.len(), 2);
    assert_eq!(outcome.rounds[1].adopted, None);
    assert_eq!(outcome.last().effects, ["stiffer face"]);
    let text = markdown(&outcome);
    assert!(text.contains("Missing effects, in the order they close the gap: stiffer face."), "{text}");
    assert!(text.contains("--set face_kn=\"2e4 N/m\""), "{text}");
}

/// The pair of tests/discrepancy.rs's scene: the "mat" is a factor on the face stiffness of the
/// run with it (`mat_factor`), which the run without it declares and ignores.
fn pair_scene(with_mat: bool) -> String {
    let face = if with_mat { "face_kn * mat_factor" } else { "face_kn" };
    "param face_kn = 5e3 N/m\nparam mat_factor = 1\nparam hammer_kg = 1 kg\n".to_string()
        + &common::hammer_scene(1e9, 1000.0, "hammer_kg", face, 0.0)
        + "drop hammer hammer plate plate height 50 mm time 30 ms rate 1e6 Hz\n"
}

/// With a with/without pair the search judges the mat's effect too (`Judge::All`): the heavier
/// hammer brings the values closer than the softening mat does, but leaves the mat's effect at
/// nothing where the reference has -27%, and the search adopts the mat.
#[test]
fn the_search_judges_the_mat_effect_too() {
    let dir = std::env::temp_dir().join(format!("impact-discrepancy-pair-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("face.obj"), FACE_OBJ).unwrap();
    std::fs::write(dir.join("with.impact"), pair_scene(true)).unwrap();
    std::fs::write(dir.join("without.impact"), pair_scene(false)).unwrap();
    // The "measurement": a 1e4 N/m face with the mat, 2e4 N/m without (mat effect -27.2%).
    let (with, without) = (peak(1.0, 1e4), peak(1.0, 2e4));
    let csv = format!(
        "quantity,condition,with_mat,without_mat,unit\n/drops/peak_impact_force at drop 1,,{with},{without},N\n"
    );
    std::fs::write(dir.join("measured.csv"), csv).unwrap();
    let effects = ["heavier hammer: hammer_kg=2 kg", "softening mat: face_kn=3e4 N/m; mat_factor=0.5"];
    let opts = options(&dir, ["with.impact", "without.impact"], effects);
    let outcome = search(&opts, &mut |_| {}).unwrap();
    let gap = |ours: f64, reference: f64| (ours - reference).abs() / reference;
    let effect = |w: f64, wo: f64| (w - wo) / wo;
    let reference_effect = effect(with, without);

    // Base: both sides 5e3 N/m, no mat effect: the effect's gap is 100%.
    let base = outcome.base.summary().unwrap();
    assert_eq!((base.values, base.effects, base.effect_gaps), (2, 1, 1));
    let base_values = (gap(peak(1.0, 5e3), with) + gap(peak(1.0, 5e3), without)) / 2.0;
    assert!((base.mean_gap - base_values).abs() < 0.01, "base values {}", base.mean_gap);
    assert!((base.mean_effect_gap - 1.0).abs() < 0.01, "base effect {}", base.mean_effect_gap);
    assert!((base.score(Judge::All) - (2.0 * base_values + 1.0) / 3.0).abs() < 0.01);

    let r1 = &outcome.rounds[0];
    let by_name = |name: &str| r1.trials.iter().find(|t| t.effects.last().map(String::as_str) == Some(name)).unwrap();
    let hammer = by_name("heavier hammer").summary().unwrap();
    let mat = by_name("softening mat").summary().unwrap();
    let hammer_values = (gap(peak(2.0, 5e3), with) + gap(peak(2.0, 5e3), without)) / 2.0;
    let (mat_with, mat_without) = (peak(1.0, 1.5e4), peak(1.0, 3e4));
    let mat_values = (gap(mat_with, with) + gap(mat_without, without)) / 2.0;
    let mat_effect_gap = gap(effect(mat_with, mat_without), reference_effect).abs();
    assert!((hammer.mean_gap - hammer_values).abs() < 0.01, "hammer values {}", hammer.mean_gap);
    assert!((hammer.mean_effect_gap - 1.0).abs() < 0.01, "hammer effect {}", hammer.mean_effect_gap);
    assert!((mat.mean_gap - mat_values).abs() < 0.01, "mat values {}", mat.mean_gap);
    assert!((mat.mean_effect_gap - mat_effect_gap).abs() < 0.02, "mat effect {}", mat.mean_effect_gap);
    // Judged by the values alone the hammer would win; judged by both, the mat does.
    assert!(hammer.score(Judge::Values) < mat.score(Judge::Values));
    assert!(mat.score(Judge::All) < hammer.score(Judge::All));
    assert_eq!(r1.trials[r1.adopted.unwrap()].effects, ["softening mat"]);
    // The heavier hammer on top overshoots both sides by 75%: not adopted.
    assert_eq!(outcome.rounds[1].adopted, None);
    let text = markdown(&outcome);
    assert!(text.contains("| the mat's effect on | reference | base | with the effects |"), "{text}");
    assert!(text.contains("Missing effects, in the order they close the gap: softening mat."), "{text}");
}

#[test]
fn effects_parse_or_say_why_not() {
    let e = Effect::parse("breakage: bonded=true; fragments = 5").unwrap();
    assert_eq!(e.name, "breakage");
    assert_eq!(e.sets, [("bonded".to_string(), "true".to_string()), ("fragments".to_string(), "5".to_string())]);
    assert!(Effect::parse("no colon").unwrap_err().contains("is not NAME: a=1; b=2 mm"));
    assert!(Effect::parse(": a=1").unwrap_err().contains("no effect name"));
    assert!(Effect::parse("x: a").unwrap_err().contains("`a` in effect `x` is not NAME=VALUE"));
    assert!(Effect::parse("x:").unwrap_err().contains("sets no parameter"));
}
