//! `foresight`: the user-facing command line. Parsing lives in [`cli`], the work in the
//! library crates; this file maps outcomes to exit codes.
mod cli;
mod commands;
mod planning;
mod sweeping;

use clap::Parser;

fn main() {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_env("FORESIGHT_LOG")
                .unwrap_or_else(|_| "warn".into()),
        )
        .with_writer(std::io::stderr)
        .init();
    let args = cli::Cli::parse();
    if let Err(failure) = commands::run(args) {
        eprintln!("error: {:#}", failure.error);
        std::process::exit(failure.code.into());
    }
}
