//! `foresight`: the user-facing command line. Parsing lives in [`cli`], the work in the
//! library crates; this file maps outcomes to exit codes.
mod cli;
mod commands;
mod evaluating;
mod planning;
mod sweeping;

use clap::Parser;

fn main() {
    // Like other Unix tools, end quietly when the reader of our output goes away
    // (`foresight ... | head`), instead of panicking on the broken pipe.
    // SAFETY: restoring the default disposition of SIGPIPE before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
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
