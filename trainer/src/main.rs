//! `foresight-train`: fits the anticipatory-cost GNN from sweep runs (see the crate docs).
use anyhow::Result;
use clap::Parser;
use foresight_trainer::train::{train, DeviceChoice, TrainConfig};
use foresight_trainer::TrainError;
use std::path::PathBuf;
use std::process::ExitCode;

/// Exit code: a flag or the data is unusable (message names the file or flag).
const EXIT_BAD_INPUT: u8 = 30;
/// Exit code: the output directory already holds a model.
const EXIT_EXISTS: u8 = 2;
/// Exit code: writing the outputs failed.
const EXIT_IO: u8 = 31;

#[derive(Debug, Parser)]
#[command(
    name = "foresight-train",
    version,
    about = "Fit the anticipatory-cost GNN from sweep shards"
)]
struct Args {
    /// Sweep run directories (each with manifest.json).
    #[arg(long, required = true, num_args = 1..)]
    data: Vec<PathBuf>,
    /// Model directory to write.
    #[arg(long)]
    out: PathBuf,
    /// Passes over the training set.
    #[arg(long, default_value_t = 10)]
    epochs: u64,
    /// Optimiser steps in all (overrides --epochs).
    #[arg(long)]
    steps: Option<u64>,
    /// Graphs per optimiser step.
    #[arg(long, default_value_t = 8)]
    batch_size: usize,
    /// Adagrad learning rate.
    #[arg(long, default_value_t = 0.02)]
    lr: f64,
    /// StepLR period in optimiser steps.
    #[arg(long, default_value_t = 1000)]
    step_size: u64,
    /// StepLR factor.
    #[arg(long, default_value_t = 0.5)]
    gamma: f64,
    /// Conv layer widths, comma-separated [default: 256,128,32,8, or the --init model's].
    #[arg(long, value_delimiter = ',')]
    hidden: Option<Vec<usize>>,
    /// Seed of initialisation, split and batch order.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// cpu or cuda.
    #[arg(long, value_enum, default_value = "cpu")]
    device: DeviceArg,
    /// Warm-start from this model directory (its vocabulary and normaliser are kept).
    #[arg(long)]
    init: Option<PathBuf>,
    /// Fraction of environments held out for validation.
    #[arg(long, default_value_t = 0.2)]
    val_fraction: f64,
    /// libtorch intra-op threads [default: libtorch's].
    #[arg(long)]
    threads: Option<usize>,
    /// Early stopping: end once the held-out MAE has not improved for N epochs, and write
    /// the epoch with the lowest held-out MAE instead of the last.
    #[arg(long, value_name = "N")]
    patience: Option<u64>,
    /// Print the final report as JSON on stdout.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum DeviceArg {
    Cpu,
    Cuda,
}

fn run(args: Args) -> Result<ExitCode> {
    let config = TrainConfig {
        data: args.data,
        out: args.out,
        epochs: args.epochs,
        steps: args.steps,
        batch_size: args.batch_size,
        lr: args.lr,
        step_size: args.step_size,
        gamma: args.gamma,
        hidden: args.hidden,
        seed: args.seed,
        device: match args.device {
            DeviceArg::Cpu => DeviceChoice::Cpu,
            DeviceArg::Cuda => DeviceChoice::Cuda,
        },
        init: args.init,
        val_fraction: args.val_fraction,
        threads: args.threads,
        patience: args.patience,
    };
    match train(&config) {
        Ok(report) => {
            if args.json {
                println!("{}", serde_json::to_string_pretty(&report)?);
            } else {
                println!(
                    "{}: {} steps, {} epochs{}; train MAE {:.2} ({} records, {} environments); \
                     held-out MAE {} ({} records, {} environments); {:.0} graphs/s",
                    config.out.display(),
                    report.steps,
                    report.epochs,
                    report
                        .best_epoch
                        .map_or(String::new(), |b| format!(" (kept epoch {b})")),
                    report.train_mae,
                    report.train_records,
                    report.train_environments,
                    report.val_mae.map_or("-".into(), |v| format!(
                        "{v:.2} = {:.2}% of the mean label",
                        report.val_mae_pct.unwrap_or(f64::NAN)
                    )),
                    report.val_records,
                    report.val_environments,
                    report.train_graphs_per_s
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        Err(e) => {
            eprintln!("error: {e}");
            Ok(ExitCode::from(match e {
                TrainError::Exists(_) => EXIT_EXISTS,
                TrainError::Io { .. } => EXIT_IO,
                _ => EXIT_BAD_INPUT,
            }))
        }
    }
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn")),
        )
        .with_writer(std::io::stderr)
        .init();
    match run(Args::parse()) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
