//! What the CLI's subcommands do, as library functions (so tests run them in-process).

use crate::commands;
use crate::output::{OutputError, ResultsFile, RunMeta};
use crate::session::Session;
use impact_lang::{Diagnostic, Interpreter, ScriptError};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// How to run a script.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// The main script.
    pub script: PathBuf,
    /// Results file; `None` writes `<script stem>.h5` in the current directory.
    pub output: Option<PathBuf>,
    /// Worker threads for the engine (`None`: rayon's default, one per core).
    pub threads: Option<usize>,
    /// Seed that overrides the script's `set seed`.
    pub seed: Option<u64>,
    /// The command line, stored in the results file.
    pub command_line: String,
    /// Parameters given from outside (`--set NAME=VALUE`): each VALUE is an expression of the
    /// language (`200 mm`), kept by the script's `param NAME = default` instead of its default.
    pub params: Vec<(String, String)>,
}

/// Why a run failed. Results written before the failure stay in the file.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{0}")]
    Script(ScriptError),
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error("cannot start {threads} worker threads: {reason}")]
    Threads { threads: usize, reason: String },
    #[error("--set {name}={text}: {why}")]
    Param { name: String, text: String, why: String },
}

/// What a finished run leaves.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// The results file written.
    pub output: PathBuf,
}

/// A `print` sink that can cross into the engine's thread pool and be read afterwards.
#[derive(Clone, Default)]
pub struct Capture(Arc<Mutex<Vec<u8>>>);

impl Capture {
    /// Everything written so far, as text.
    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.0.lock().unwrap_or_else(|e| e.into_inner())).into_owned()
    }
}

impl Write for Capture {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Where `print` output goes.
pub enum Sink {
    Stdout,
    Capture(Capture),
}

/// Runs a script: parse, check, execute, writing the results file incrementally.
pub fn run(opts: &RunOptions, sink: Sink) -> Result<RunOutcome, RunError> {
    let output = opts.output.clone().unwrap_or_else(|| default_output(&opts.script));
    let source = std::fs::read(&opts.script).ok().map(|b| String::from_utf8_lossy(&b).into_owned());
    let meta = RunMeta {
        script_path: opts.script.display().to_string(),
        script_source: source.unwrap_or_default(),
        seed: opts.seed.unwrap_or(0),
        command_line: opts.command_line.clone(),
    };
    with_pool(opts.threads, || {
        let results = ResultsFile::create(&output, &meta)?;
        let mut interp = Interpreter::new(commands::registry(), Session::new(opts.seed, Some(results)));
        interp.host.script_dir = opts.script.parent().map(Path::to_path_buf).unwrap_or_default();
        interp.host.script_source = meta.script_source.clone();
        for (name, text) in &opts.params {
            match interp.eval_text(text) {
                Ok(value) => interp.set_param(name, value),
                Err(why) => {
                    let e = RunError::Param { name: name.clone(), text: text.clone(), why };
                    interp.host.flush(&format!("failed: {e}"))?;
                    return Err(e);
                }
            }
        }
        match sink {
            Sink::Stdout => {}
            Sink::Capture(c) => interp.set_output(Box::new(c)),
        }
        let ran = interp.run_file(&opts.script);
        let status = match &ran {
            Ok(()) => "completed".to_string(),
            Err(e) => format!("failed: {e}"),
        };
        // The seed may have come from the script's `set seed`: record the one used.
        let flushed = interp.host.flush(&status);
        if let Some(r) = interp.host.results.as_mut() {
            r.set_seed(interp.host.seed)?;
        }
        ran.map_err(RunError::Script)?;
        flushed?;
        Ok(RunOutcome { output: output.clone() })
    })?
}

/// The static pass over each script: every diagnostic of every file.
pub fn check(scripts: &[PathBuf]) -> Vec<Diagnostic> {
    let registry = commands::registry();
    scripts.iter().flat_map(|p| impact_lang::check_file(&registry, p)).collect()
}

/// The reference text of every command, function and event.
pub fn command_reference() -> String {
    commands::registry().reference()
}

/// Runs `f` inside a rayon pool of `threads` workers (the engine's parallel stages use it).
pub fn with_pool<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> Result<T, RunError> {
    let n = threads.unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        // The interpreter runs on a pool thread: give it room for deep script recursion.
        .stack_size(64 << 20)
        .build()
        .map_err(|e| RunError::Threads { threads: n, reason: e.to_string() })?;
    Ok(pool.install(f))
}

/// The engine vocabulary as Markdown (docs/commands.md is this text; a test keeps it current).
pub fn command_reference_markdown() -> String {
    use impact_lang::ArgKind;
    use std::fmt::Write as _;
    let registry = commands::registry();
    let mut s = String::from(
        "# Commands, functions and events\n\n\
         Generated from the command registry (`impact commands` prints the same as text); \
         `tests/commands_doc.rs` fails when this file and the registry disagree \
         (`UPDATE_DOCS=1 cargo test --release --test commands_doc` rewrites it). \
         Values are SI inside; give units in scripts. The language itself is in docs/language.md.\n\n## Commands\n",
    );
    for c in registry.commands() {
        let _ = write!(s, "\n### `{}`\n\n{}\n\n", c.path, c.doc);
        if c.args.is_empty() {
            continue;
        }
        s.push_str("| argument | form | accepts | default |\n|---|---|---|---|\n");
        for a in &c.args {
            let form = if a.positional {
                format!("`<{}>{}`", a.name, if a.repeated { "..." } else { "" })
            } else if matches!(a.kind, ArgKind::Flag) {
                format!("`{}`", a.name)
            } else {
                format!("`{} <value>`", a.name)
            };
            let default = match (a.default, a.required) {
                (Some(d), _) => format!("`{d}`"),
                (None, true) => "required".into(),
                (None, false) => "optional".into(),
            };
            let _ = writeln!(
                s,
                "| {} — {} | {form} | {} | {default} |",
                a.name,
                a.doc,
                a.kind.describe().replace('|', "\\|")
            );
        }
    }
    s.push_str("\n## Functions\n\n| function | returns | meaning |\n|---|---|---|\n");
    for f in registry.functions() {
        let params: Vec<&str> = f.params.iter().map(|p| p.name).collect();
        let call = if params.is_empty() { f.name.to_string() } else { format!("{}({})", f.name, params.join(", ")) };
        let _ = writeln!(s, "| `{call}` | {} | {} |", f.returns.describe(), f.doc);
    }
    s.push_str("\n## Events\n\n| event | when |\n|---|---|\n");
    for e in registry.events() {
        let _ = writeln!(s, "| `{}` | {} |", e.name, e.doc);
    }
    s.push_str("\n## Run-time error codes of the engine commands\n\n(The language's own codes are in docs/language.md.)\n\n| code | meaning |\n|---|---|\n");
    for (code, meaning) in commands::ENGINE_CODES {
        let _ = writeln!(s, "| `{code}` | {meaning} |");
    }
    s
}

fn default_output(script: &Path) -> PathBuf {
    let stem = script.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "results".into());
    PathBuf::from(format!("{stem}.h5"))
}
