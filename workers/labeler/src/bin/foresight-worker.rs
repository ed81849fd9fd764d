//! `foresight-worker`: a planner worker process, spawned by the coordinator of `foresight sweep`.
use clap::Parser;

/// Serves labelling jobs on one iceoryx2 request-response service until its parent exits.
#[derive(Debug, Parser)]
#[command(name = "foresight-worker", version, about)]
struct Args {
    /// The service to serve (the coordinator chooses it).
    #[arg(long)]
    service: String,
}

fn main() -> anyhow::Result<()> {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn")),
        )
        .with_writer(std::io::stderr)
        .init();
    let args = Args::parse();
    foresight_labeler::ipc::serve(&args.service)?;
    Ok(())
}
