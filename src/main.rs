//! The hrigym command line: render scenes and episodes to video, generate data, train and
//! evaluate predictors, controllers and policies, and benchmark the stack.
//!
//! Every subcommand reports failures as one clear message (file, name, expected value) and a
//! non-zero exit status; nothing panics on bad input.

mod bench;
mod benchmark_cmd;
mod compare;
mod controllers_cmd;
mod data_cmd;
mod episode_video;
mod eval_cmd;
mod infogail_cmd;
mod intent_cmd;
mod preflight;
mod render_cmd;
mod tables_cmd;
mod train_cmd;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Parser, Subcommand};

/// hrigym: a physics-simulated human-robot interaction gym.
#[derive(Debug, Parser)]
#[command(name = "hrigym", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Render a scene (its showcase motion) to an H.264 MP4.
    Render(render_cmd::RenderArgs),
    /// Benchmarks against a baseline measured in the same run.
    Bench(bench::BenchArgs),
    /// Generate and preprocess datasets.
    Data(data_cmd::DataArgs),
    /// Evaluate the prediction baselines on a dataset and write a report.
    EvalPredictors(eval_cmd::EvalArgs),
    /// Score intent lookahead runs per lookahead ([glove-telemanip]'s Table 1).
    EvalIntent(intent_cmd::EvalIntentArgs),
    /// Score InfoGAIL runs by [infogail-thesis]'s evaluation (size recovery per start, beside the paper's).
    EvalInfogail(infogail_cmd::EvalInfoGailArgs),
    /// Run controllers and policies of a task over seeded episodes.
    EvalControllers(controllers_cmd::ControllersArgs),
    /// Train a learner through a run folder (checkpoints, TensorBoard, exact resume).
    Train(train_cmd::TrainArgs),
    /// Print the tables of tasks, algorithms and policies (Markdown, from the registries).
    Tables(tables_cmd::TablesArgs),
    /// Run every method of a suite on fixed evaluation seeds and write the leaderboard.
    Benchmark(benchmark_cmd::BenchmarkArgs),
}

/// Keeps large freed blocks in glibc's heap: by default every block above 128 KiB is mmapped and
/// returned to the OS when freed, so each libtorch op on a batch of a few thousand samples
/// page-faults its output into existence (measured on `bench trpo`:
/// docs/algorithms/infogail.md, "Time"). The same as setting `MALLOC_MMAP_THRESHOLD_`,
/// `MALLOC_TRIM_THRESHOLD_` and `MALLOC_TOP_PAD_`.
fn tune_allocator() {
    // SAFETY: mallopt only changes glibc's allocator parameters; called before any thread starts.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 256 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 512 << 20);
        libc::mallopt(libc::M_TOP_PAD, 64 << 20);
    }
}

fn main() -> std::process::ExitCode {
    tune_allocator();
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    // Ctrl-C (or SIGTERM): `train` stops after its iteration with a checkpoint (a second Ctrl-C exits);
    // every other command removes its partial outputs and exits with 130.
    let interrupt = Arc::new(AtomicBool::new(false));
    let training = matches!(cli.command, Command::Train(_));
    let flag = interrupt.clone();
    let handler = ctrlc::set_handler(move || {
        if training && !flag.swap(true, Ordering::SeqCst) {
            return;
        }
        hrigym_sim::partial::remove_registered();
        // _exit, not exit: the main thread may be inside MuJoCo's renderer or ffmpeg's pipe, and
        // exit's atexit handlers (EGL teardown among them) must not run under it.
        // SAFETY: _exit takes a plain status and never returns; nothing is shared.
        unsafe { libc::_exit(130) };
    });
    if let Err(e) = handler {
        eprintln!("warning: no Ctrl-C handler ({e}); an interrupt may leave partial outputs");
    }
    // libtorch single-threaded: parallelism comes from environments, not from OpenMP.
    hrigym_agents::init_torch(None);
    let result = match cli.command {
        Command::Render(args) => render_cmd::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::Data(args) => data_cmd::run(&args),
        Command::EvalPredictors(args) => eval_cmd::run(&args),
        Command::EvalControllers(args) => controllers_cmd::run(&args),
        Command::EvalIntent(args) => intent_cmd::run(&args),
        Command::EvalInfogail(args) => infogail_cmd::run(&args),
        Command::Tables(args) => tables_cmd::run(&args),
        Command::Benchmark(args) => benchmark_cmd::run(&args),
        Command::Train(args) => match train_cmd::run(&args, interrupt) {
            // Interrupted: the checkpoint is written; exit as an interrupted program does.
            Ok(true) => return std::process::ExitCode::from(130),
            Ok(false) => Ok(()),
            Err(e) => Err(e),
        },
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // Numbers short: serde prints a float's every digit (1e308 as 309 of them).
            eprintln!(
                "error: {}",
                hrigym_sim::check::short_numbers(&format!("{e:#}"))
            );
            std::process::ExitCode::FAILURE
        }
    }
}
