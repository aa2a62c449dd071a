//! `impact discrepancy`: which candidate physical effect closes the gap between a model and a
//! reference table (measured data, the paper's values). The model's scripts run as they are
//! (the base), then once per candidate effect (a set of `param` values, `--set`); each run is
//! compared with the reference (`impact compare`), the effect that shrinks the score most (the
//! mean gap of the values and of the mat's effects, [`Judge`]) is adopted, and the search goes
//! on from there with the effects left (greedy), until none shrinks it further.

use crate::app::{self, RunError, RunOptions, Sink};
pub use crate::compare::Judge;
use crate::compare::{self, CompareError, CompareOptions, Report, Summary};
use std::fmt::Write as _;
use std::path::PathBuf;

/// A candidate physical effect: a name and the parameter values that add it to the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Effect {
    /// What the effect is, e.g. `breakage`.
    pub name: String,
    /// `param` values that switch it on (`bonded`, `true`).
    pub sets: Vec<(String, String)>,
}

impl Effect {
    /// Parses `NAME: a=1; b=200 mm` (values are expressions of the language, so `;` separates
    /// them, not `,`).
    pub fn parse(text: &str) -> Result<Effect, String> {
        let (name, sets) = text.split_once(':').ok_or_else(|| format!("`{text}` is not NAME: a=1; b=2 mm"))?;
        let name = name.trim();
        if name.is_empty() {
            return Err(format!("`{text}` has no effect name before `:`"));
        }
        let sets = sets
            .split(';')
            .filter(|s| !s.trim().is_empty())
            .map(|s| match s.split_once('=') {
                Some((k, v)) if !k.trim().is_empty() && !v.trim().is_empty() => {
                    Ok((k.trim().to_string(), v.trim().to_string()))
                }
                _ => Err(format!("`{}` in effect `{name}` is not NAME=VALUE", s.trim())),
            })
            .collect::<Result<Vec<_>, _>>()?;
        if sets.is_empty() {
            return Err(format!("effect `{name}` sets no parameter"));
        }
        Ok(Effect { name: name.to_string(), sets })
    }

    fn sets_text(&self) -> String {
        self.sets.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join("; ")
    }
}

/// What `impact discrepancy` was asked for.
#[derive(Debug, Clone)]
pub struct DiscrepancyOptions {
    /// The model's script with the mat (or the only one).
    pub with_mat: Option<PathBuf>,
    /// The model's script without the mat.
    pub without_mat: Option<PathBuf>,
    /// The reference table (`impact compare`'s).
    pub reference: PathBuf,
    /// Relative gap counted as agreement (0.25).
    pub tolerance: f64,
    /// What a trial is judged by: the values, the mat's effects or both.
    pub judge: Judge,
    /// Parameter values of every run (`--set`), before any effect's.
    pub base: Vec<(String, String)>,
    /// The candidate effects, in the order given.
    pub effects: Vec<Effect>,
    /// Most effects adopted one after another.
    pub rounds: usize,
    /// Directory of the runs' results files (created).
    pub out_dir: PathBuf,
    /// Worker threads of each run.
    pub threads: Option<usize>,
}

/// A failure that stops the search (a failing variant does not: it is reported and skipped).
#[derive(Debug, thiserror::Error)]
pub enum DiscrepancyError {
    #[error("nothing to run: give the model's script with --with-mat, --without-mat or both")]
    NoScripts,
    #[error("no candidate effect given (--effect \"NAME: param=value\")")]
    NoEffects,
    #[error("cannot create the output directory {dir}: {source}")]
    OutputDir { dir: PathBuf, source: std::io::Error },
    #[error("the base model fails: {0}")]
    Base(String),
    #[error(transparent)]
    Compare(#[from] CompareError),
}

/// One run of the model pair with a set of effects, compared with the reference.
#[derive(Debug, Clone)]
pub struct Trial {
    /// The effects switched on, in the order adopted (the last is the one tried).
    pub effects: Vec<String>,
    /// The comparison, or why the runs failed.
    pub result: Result<Report, String>,
}

impl Trial {
    pub fn summary(&self) -> Option<Summary> {
        self.result.as_ref().ok().map(Report::summary)
    }
}

/// One round: every effect left, tried on top of those adopted so far.
#[derive(Debug, Clone)]
pub struct Round {
    pub trials: Vec<Trial>,
    /// The trial adopted (the lowest score, if below the round's start), by index.
    pub adopted: Option<usize>,
}

/// What the search found.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub base: Trial,
    pub rounds: Vec<Round>,
    pub tolerance: f64,
    pub judge: Judge,
    /// The effects given, to name their parameter values.
    pub effects: Vec<Effect>,
}

impl Outcome {
    /// The trial the search ended with: the last adopted, else the base.
    pub fn last(&self) -> &Trial {
        self.rounds.iter().rev().find_map(|r| r.adopted.map(|i| &r.trials[i])).unwrap_or(&self.base)
    }
}

/// Runs the search.
pub fn search(opts: &DiscrepancyOptions, log: &mut dyn FnMut(&str)) -> Result<Outcome, DiscrepancyError> {
    if opts.with_mat.is_none() && opts.without_mat.is_none() {
        return Err(DiscrepancyError::NoScripts);
    }
    if opts.effects.is_empty() {
        return Err(DiscrepancyError::NoEffects);
    }
    std::fs::create_dir_all(&opts.out_dir)
        .map_err(|source| DiscrepancyError::OutputDir { dir: opts.out_dir.clone(), source })?;
    let base = trial(opts, &[], log);
    let start = match &base.result {
        Ok(r) => r.summary(),
        Err(why) => return Err(DiscrepancyError::Base(why.clone())),
    };
    let mut adopted: Vec<usize> = Vec::new();
    let mut current = start;
    let mut rounds = Vec::new();
    for _ in 0..opts.rounds {
        let left: Vec<usize> = (0..opts.effects.len()).filter(|i| !adopted.contains(i)).collect();
        if left.is_empty() {
            break;
        }
        let trials: Vec<Trial> = left
            .iter()
            .map(|&i| {
                let chain: Vec<usize> = adopted.iter().copied().chain([i]).collect();
                trial(opts, &chain, log)
            })
            .collect();
        // Only a trial that compares as many values and effects as the base can be judged
        // against it.
        let comparable = |s: &Summary| s.values == start.values && s.effect_gaps == start.effect_gaps;
        let best = trials
            .iter()
            .enumerate()
            .filter_map(|(k, t)| t.summary().filter(comparable).map(|s| (k, s.score(opts.judge))))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        let pick = best.filter(|(_, score)| *score < current.score(opts.judge)).map(|(k, _)| k);
        if let Some(k) = pick {
            adopted.push(left[k]);
            current = trials[k].summary().unwrap_or(current);
        }
        rounds.push(Round { trials, adopted: pick });
        if pick.is_none() {
            break;
        }
    }
    Ok(Outcome { base, rounds, tolerance: opts.tolerance, judge: opts.judge, effects: opts.effects.clone() })
}

/// Runs the model with the effects `chain` (indices into `opts.effects`) and compares it.
fn trial(opts: &DiscrepancyOptions, chain: &[usize], log: &mut dyn FnMut(&str)) -> Trial {
    let names: Vec<String> = chain.iter().map(|&i| opts.effects[i].name.clone()).collect();
    let label = if names.is_empty() { "base".to_string() } else { names.join("+") };
    let file_stem: String =
        label.chars().map(|c| if c.is_ascii_alphanumeric() || c == '+' || c == '-' { c } else { '_' }).collect();
    let mut params = opts.base.clone();
    for &i in chain {
        params.extend(opts.effects[i].sets.iter().cloned());
    }
    let mut outputs: [Option<PathBuf>; 2] = [None, None];
    for (k, (script, side)) in
        [(&opts.with_mat, "with_mat"), (&opts.without_mat, "without_mat")].into_iter().enumerate()
    {
        let Some(script) = script else { continue };
        let output = opts.out_dir.join(format!("{file_stem}.{side}.h5"));
        log(&format!("discrepancy: {label}: running {} -> {}", script.display(), output.display()));
        let run = RunOptions {
            script: script.clone(),
            output: Some(output.clone()),
            threads: opts.threads,
            seed: None,
            command_line: format!("impact discrepancy ({label})"),
            params: params.clone(),
        };
        if let Err(e) = app::run(&run, Sink::Capture(app::Capture::default())) {
            let why = match e {
                RunError::Script(s) => s.render_plain(100),
                other => other.to_string(),
            };
            return Trial { effects: names, result: Err(format!("{}: {why}", script.display())) };
        }
        outputs[k] = Some(output);
    }
    let [with_mat, without_mat] = outputs;
    let copts = CompareOptions { with_mat, without_mat, reference: opts.reference.clone(), tolerance: opts.tolerance };
    Trial { effects: names, result: compare::compare(&copts).map_err(|e| e.to_string()) }
}

/// The search as Markdown: the base, each round's trials, the effects adopted and the gap per
/// quantity (and per mat effect) at the start and at the end.
pub fn markdown(o: &Outcome) -> String {
    let pct = |f: f64| format!("{:.1}%", 100.0 * f);
    let tol = format!("{}%", (1e4 * o.tolerance).round() / 100.0);
    let judged = match o.judge {
        Judge::Values => "the mean |gap| of the values",
        Judge::Effects => "the mean |gap| of the mat's effects",
        Judge::All => "the mean |gap| of the values and the mat's effects",
    };
    let line = |t: &Trial| match t.summary() {
        Some(m) => format!(
            "{} of {} values within {tol}, mean |gap| {}; the mat's effect: {} of {} with the reference's sign, mean |gap| {}; score {}",
            m.values_within,
            m.values,
            pct(m.mean_gap),
            m.effects_signed,
            m.effects,
            pct(m.mean_effect_gap),
            pct(m.score(o.judge))
        ),
        None => "failed".to_string(),
    };
    let score = |t: &Trial| t.summary().map(|m| m.score(o.judge));
    let mut s = format!("Judged by {judged} (the score).\n\nBase model: {}\n", line(&o.base));
    let mut start = score(&o.base).unwrap_or(f64::NAN);
    for (n, round) in o.rounds.iter().enumerate() {
        let _ = write!(
            s,
            "\nRound {}: each effect left, on top of those adopted\n\n| effect | parameters | values within {tol} | mean abs. gap | mat's effects: sign right | mean abs. gap | score | change |\n|---|---|---|---|---|---|---|---|\n",
            n + 1
        );
        for (k, t) in round.trials.iter().enumerate() {
            let name = t.effects.last().cloned().unwrap_or_default();
            let sets = o.effects.iter().find(|e| e.name == name).map(Effect::sets_text).unwrap_or_default();
            let mark = if round.adopted == Some(k) { " (adopted)" } else { "" };
            match (&t.result, t.summary()) {
                (Ok(_), Some(m)) => {
                    let _ = writeln!(
                        s,
                        "| {name}{mark} | {sets} | {} of {} | {} | {} of {} | {} | {} | {:+.1} points |",
                        m.values_within,
                        m.values,
                        pct(m.mean_gap),
                        m.effects_signed,
                        m.effects,
                        pct(m.mean_effect_gap),
                        pct(m.score(o.judge)),
                        100.0 * (m.score(o.judge) - start)
                    );
                }
                (Err(why), _) => {
                    let first = why.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
                    let _ = writeln!(
                        s,
                        "| {name} | {sets} | run failed: {} | - | - | - | - | - |",
                        first.replace('|', "/")
                    );
                }
                _ => {}
            }
        }
        match round.adopted {
            Some(k) => {
                let m = score(&round.trials[k]).unwrap_or(start);
                let name = round.trials[k].effects.last().cloned().unwrap_or_default();
                let _ = writeln!(s, "\nAdopted: {name} (score {} -> {}).", pct(start), pct(m));
                start = m;
            }
            None => s.push_str("\nNo effect left shrinks the score: the search stops.\n"),
        }
    }
    let last = o.last();
    if last.effects.is_empty() {
        s.push_str("\nNo candidate effect closes any of the gap.\n");
        return s;
    }
    let sets: Vec<String> = last
        .effects
        .iter()
        .filter_map(|n| o.effects.iter().find(|e| &e.name == n))
        .flat_map(|e| e.sets.iter().map(|(k, v)| format!("--set {k}=\"{v}\"")))
        .collect();
    let _ = writeln!(
        s,
        "\nMissing effects, in the order they close the gap: {}.\nThe model with them: {}\n{}",
        last.effects.join(", "),
        sets.join(" "),
        line(last)
    );
    if let (Ok(before), Ok(after)) = (&o.base.result, &last.result) {
        s.push_str(&gap_table(before, after));
    }
    s
}

/// Each quantity's gap, and each mat effect, in the base and with the effects adopted.
fn gap_table(before: &Report, after: &Report) -> String {
    let mut s = String::from("\n| quantity | side | gap, base | gap, with the effects |\n|---|---|---|---|\n");
    let pair = before.runs.iter().all(Option::is_some);
    let mut effects = String::new();
    for b in before.compared() {
        let Some(a) = after.compared().find(|a| a.row.line == b.row.line) else { continue };
        for (which, side) in [(compare::Side::WithMat, "with the mat"), (compare::Side::WithoutMat, "without the mat")]
        {
            let side = if pair { side } else { "-" };
            if let (Some(gb), Some(ga)) = (b.gap(which), a.gap(which)) {
                let _ = writeln!(s, "| {} | {side} | {:+.1}% | {:+.1}% |", b.row.quantity, 100.0 * gb, 100.0 * ga);
            }
        }
        if let (Some((p, eb)), Some((_, ea))) = (b.mat_effect(), a.mat_effect()) {
            let _ = writeln!(
                effects,
                "| {} | {:+.1}% | {:+.1}% | {:+.1}% |",
                b.row.quantity,
                100.0 * p,
                100.0 * eb,
                100.0 * ea
            );
        }
    }
    if !effects.is_empty() {
        s.push_str("\n| the mat's effect on | reference | base | with the effects |\n|---|---|---|---|\n");
        s.push_str(&effects);
    }
    s
}
