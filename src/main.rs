//! The `impact` command-line program: argument parsing and rendering; the work is in `impact::app`.

use clap::{Parser, Subcommand, ValueEnum};
use impact::app::{self, RunError, RunOptions, Sink};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "impact", version, about = "Coupled discrete-continuum engine driven by .impact scripts")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a script and write its results as HDF5.
    Run {
        script: PathBuf,
        /// Results file (default: the script's name with .h5, in the current directory).
        #[arg(short, long)]
        output: Option<PathBuf>,
        /// Worker threads (default: one per core). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Random seed; overrides the script's `set seed`.
        #[arg(long)]
        seed: Option<u64>,
        /// Give a parameter of the script (`param NAME = default`) a value, an expression with
        /// its unit: `--set h_d="200 mm"`. Repeatable.
        #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_param)]
        params: Vec<(String, String)>,
    },
    /// Check scripts without running them; prints every diagnostic, exits 1 if there is any.
    Check {
        #[arg(required = true)]
        scripts: Vec<PathBuf>,
    },
    /// List every command, function and event scripts can use.
    Commands,
    /// Print a results file as sorted text with rounded numbers.
    Dump { results: PathBuf },
    /// Write PNG and SVG figures of results files, overlaying every file given.
    Plot {
        #[arg(required = true)]
        results: Vec<PathBuf>,
        /// Directory for the figures (created if missing).
        #[arg(short, long)]
        output: PathBuf,
        /// Only datasets whose path is, ends with or starts with NAME (e.g. `settlement`).
        #[arg(long, value_name = "NAME")]
        only: Option<String>,
    },
    /// Compare runs with a reference table (the paper's values): each value's gap and the mat's effect.
    Compare {
        /// Results file of the run with the rubber mat.
        #[arg(long, value_name = "RESULTS")]
        with_mat: Option<PathBuf>,
        /// Results file of the run without the mat.
        #[arg(long, value_name = "RESULTS")]
        without_mat: Option<PathBuf>,
        /// Reference table (CSV: quantity, condition, with_mat, without_mat, unit[, source]),
        /// e.g. ../shared/reference/paper-values.csv.
        #[arg(long, value_name = "CSV")]
        reference: PathBuf,
        /// Largest gap, in percent of the reference, that counts as agreement.
        #[arg(long, default_value_t = 25.0, value_name = "PERCENT")]
        tolerance: f64,
        /// Markdown table (for docs/validation.md) or CSV (for scripts).
        #[arg(long, value_enum, default_value_t = Format::Markdown)]
        format: Format,
    },
    /// Find the physical effect a model lacks: run it with each candidate effect (parameter
    /// values), compare each with a reference table, adopt the one that shrinks the gap most, repeat.
    Discrepancy {
        /// The model's script with the rubber mat (or the only one).
        #[arg(long, value_name = "SCRIPT")]
        with_mat: Option<PathBuf>,
        /// The model's script without the mat.
        #[arg(long, value_name = "SCRIPT")]
        without_mat: Option<PathBuf>,
        /// Reference table (as for `impact compare`).
        #[arg(long, value_name = "CSV")]
        reference: PathBuf,
        /// A candidate effect: `NAME: param=value; param=value` (repeatable).
        #[arg(long = "effect", value_name = "EFFECT", required = true)]
        effects: Vec<String>,
        /// Parameter values of every run, before the effects' (`NAME=VALUE`, repeatable).
        #[arg(long = "set", value_name = "NAME=VALUE", value_parser = parse_param)]
        params: Vec<(String, String)>,
        /// Most effects adopted one after another.
        #[arg(long, default_value_t = 3)]
        rounds: usize,
        /// Directory for the runs' results files.
        #[arg(short, long, default_value = "discrepancy")]
        output: PathBuf,
        /// Worker threads of each run. Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Largest gap, in percent of the reference, that counts as agreement.
        #[arg(long, default_value_t = 25.0, value_name = "PERCENT")]
        tolerance: f64,
        /// What a trial is judged by: the mean gap of the values, of the mat's effects, or of
        /// both together.
        #[arg(long, value_enum, default_value_t = JudgeArg::All)]
        judge: JudgeArg,
    },
    /// Benchmarks.
    Bench {
        #[command(subcommand)]
        which: Bench,
    },
}

#[derive(Subcommand)]
enum Bench {
    /// The settle scene of ../shared/bench (10,000 spheres in a box, as LIGGGHTS runs it).
    Settle {
        /// LIGGGHTS data file with the initial packing.
        #[arg(long)]
        packing: PathBuf,
        #[arg(long, default_value_t = 20_000)]
        steps: u64,
        #[arg(long, default_value_t = 1)]
        threads: usize,
        #[arg(long, value_enum, default_value_t = Model::Hertz)]
        model: Model,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum Format {
    Markdown,
    Csv,
}

#[derive(Clone, Copy, ValueEnum)]
enum JudgeArg {
    Values,
    Effects,
    All,
}

#[derive(Clone, Copy, ValueEnum)]
enum Model {
    Hertz,
    Linear,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run { script, output, threads, seed, params } => {
            let command_line = std::env::args().collect::<Vec<_>>().join(" ");
            let opts = RunOptions { script, output, threads, seed, command_line, params };
            match app::run(&opts, Sink::Stdout) {
                Ok(done) => {
                    eprintln!("results: {}", done.output.display());
                    ExitCode::SUCCESS
                }
                Err(RunError::Script(e)) => {
                    for d in e.diagnostics {
                        eprintln!("{:?}", miette::Report::new(d));
                    }
                    ExitCode::FAILURE
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Check { scripts } => {
            let diags = app::check(&scripts);
            let n = diags.len();
            for d in diags {
                eprintln!("{:?}", miette::Report::new(d));
            }
            if n == 0 {
                ExitCode::SUCCESS
            } else {
                eprintln!("{n} diagnostic(s)");
                ExitCode::FAILURE
            }
        }
        Command::Commands => {
            print!("{}", app::command_reference());
            ExitCode::SUCCESS
        }
        Command::Dump { results } => match impact::output::digest(&results) {
            Ok(text) => {
                print!("{text}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::FAILURE
            }
        },
        Command::Plot { results, output, only } => {
            match impact::plot::plot_files(&results, &impact::plot::PlotOptions { out_dir: output.clone(), only }) {
                Ok(files) => {
                    eprintln!("{} figures (PNG and SVG) in {}", files.len() / 2, output.display());
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Compare { with_mat, without_mat, reference, tolerance, format } => {
            let opts =
                impact::compare::CompareOptions { with_mat, without_mat, reference, tolerance: tolerance / 100.0 };
            match impact::compare::compare(&opts) {
                Ok(report) => {
                    match format {
                        Format::Markdown => print!("{}", impact::compare::markdown(&report)),
                        Format::Csv => print!("{}", impact::compare::csv_table(&report)),
                    }
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Discrepancy {
            with_mat,
            without_mat,
            reference,
            effects,
            params,
            rounds,
            output,
            threads,
            tolerance,
            judge,
        } => {
            use impact::discrepancy::{DiscrepancyOptions, Effect, Judge, markdown, search};
            let judge = match judge {
                JudgeArg::Values => Judge::Values,
                JudgeArg::Effects => Judge::Effects,
                JudgeArg::All => Judge::All,
            };
            let effects = match effects.iter().map(|e| Effect::parse(e)).collect::<Result<Vec<_>, _>>() {
                Ok(e) => e,
                Err(why) => {
                    eprintln!("error: --effect {why}");
                    return ExitCode::from(2);
                }
            };
            let opts = DiscrepancyOptions {
                with_mat,
                without_mat,
                reference,
                tolerance: tolerance / 100.0,
                judge,
                base: params,
                effects,
                rounds,
                out_dir: output,
                threads,
            };
            match search(&opts, &mut |line| eprintln!("{line}")) {
                Ok(outcome) => {
                    print!("{}", markdown(&outcome));
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Bench { which: Bench::Settle { packing, steps, threads, model } } => {
            bench_settle(packing, steps, threads, model)
        }
    }
}

/// `NAME=VALUE` of `--set`.
fn parse_param(s: &str) -> Result<(String, String), String> {
    match s.split_once('=') {
        Some((name, value)) if !name.trim().is_empty() && !value.trim().is_empty() => {
            Ok((name.trim().to_string(), value.trim().to_string()))
        }
        _ => Err(format!("`{s}` is not NAME=VALUE (e.g. h_d=\"200 mm\")")),
    }
}

fn bench_settle(packing: PathBuf, steps: u64, threads: usize, model: Model) -> ExitCode {
    use impact_dem::bench::{BenchModel, BenchOptions, run_settle};
    let model = match model {
        Model::Hertz => BenchModel::Hertz,
        Model::Linear => BenchModel::Linear,
    };
    let opts = BenchOptions { steps, model, ..BenchOptions::default() };
    let path = packing.display().to_string();
    match app::with_pool(Some(threads), || run_settle(&path, &opts)) {
        Ok(Ok(r)) => {
            println!(
                "impact bench settle: {} spheres, {} steps, {} thread(s), {model:?} contacts",
                r.spheres, r.steps, r.threads
            );
            println!("wall time: {:.3} s", r.wall_time);
            println!("sphere-sphere contacts: {}", r.pair_contacts);
            println!("sphere-wall contacts: {}", r.wall_contacts);
            println!("kinetic energy translational: {:.6e} J", r.kinetic_translational);
            println!("kinetic energy rotational: {:.6e} J", r.kinetic_rotational);
            println!("sphere-steps/s: {:.4e}", r.sphere_steps_per_s);
            ExitCode::SUCCESS
        }
        Ok(Err(e)) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
