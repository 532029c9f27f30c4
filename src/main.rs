//! The `stochtower` binary: parse the CLI and call into the library.

use std::io::Read;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use serde_json::Value;
use stochtower::config::Config;
use stochtower::problem::Problem;
use stochtower::processes::{self, ProcessError, Silent};

#[derive(Parser)]
#[command(
    name = "stochtower",
    version,
    about = "Stochastic response of wind-turbine towers"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Runs one process in the foreground and prints its results document as JSON.
    Run {
        /// Process id: modal, analytic, ar1-fit, tower-drag.
        process: String,
        /// JSON file with the inputs (`{"inputs": {...}}` or the inputs object itself); `-` reads
        /// standard input.
        inputs: String,
    },
    /// Lists the processes.
    Processes,
    /// Starts the service (OGC API - Processes, dashboard at /).
    Serve {
        /// TOML file overriding config/default.toml (any subset of keys).
        #[arg(long)]
        config: Option<String>,
        /// Address to listen on (default 127.0.0.1:8080).
        #[arg(long, env = "STOCHTOWER_BIND")]
        bind: Option<String>,
        /// SQLite database file (default ./stochtower.db).
        #[arg(long, env = "STOCHTOWER_DATABASE")]
        database: Option<String>,
        /// Solver workers (default one per core).
        #[arg(long, env = "STOCHTOWER_WORKERS")]
        workers: Option<usize>,
    },
    /// Prints the OpenAPI document (regenerate the committed copy with
    /// `cargo run -- openapi > openapi/openapi.json`).
    Openapi,
}

fn read_inputs(path: &str) -> Result<Value, Box<Problem>> {
    let text = if path == "-" {
        let mut s = String::new();
        std::io::stdin()
            .read_to_string(&mut s)
            .map(|_| s)
            .map_err(|e| e.to_string())
    } else {
        std::fs::read_to_string(path).map_err(|e| e.to_string())
    }
    .map_err(|e| {
        Box::new(
            Problem::new("unreadable-inputs", "Cannot read the inputs", 400)
                .with_detail(format!("{path}: {e}")),
        )
    })?;
    let body: Value = serde_json::from_str(&text).map_err(|e| {
        Problem::new("malformed-json", "Malformed JSON", 400).with_detail(format!("{path}: {e}"))
    })?;
    // Accept the execute-request body or the bare inputs object.
    Ok(match body {
        Value::Object(mut map) if map.len() == 1 && map.contains_key("inputs") => {
            map.remove("inputs").unwrap_or(Value::Null)
        }
        other => other,
    })
}

fn fail(problem: &Problem, code: u8) -> ExitCode {
    eprintln!(
        "{}",
        serde_json::to_string_pretty(problem).unwrap_or_else(|_| problem.title.clone())
    );
    ExitCode::from(code)
}

fn init_tracing() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info,sqlx=warn"));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .try_init();
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run { process, inputs } => {
            let inputs = match read_inputs(&inputs) {
                Ok(v) => v,
                Err(p) => return fail(&p, 2),
            };
            match processes::run_to_completion(&process, &inputs, &Silent) {
                Ok(results) => {
                    println!(
                        "{}",
                        serde_json::to_string_pretty(&results).expect("JSON value serialises")
                    );
                    ExitCode::SUCCESS
                }
                Err(
                    e @ (ProcessError::InvalidInputs(_)
                    | ProcessError::LimitExceeded { .. }
                    | ProcessError::UnknownProcess(_)),
                ) => fail(&e.to_problem(), 2),
                Err(e) => fail(&e.to_problem(), 1),
            }
        }
        Command::Serve {
            config,
            bind,
            database,
            workers,
        } => {
            init_tracing();
            let mut cfg = match config.as_deref().map(Config::from_file).transpose() {
                Ok(c) => c.unwrap_or_default(),
                Err(e) => {
                    eprintln!("stochtower: {e}");
                    return ExitCode::from(2);
                }
            };
            if let Some(b) = bind {
                cfg.bind = b;
            }
            if let Some(d) = database {
                cfg.database = d;
            }
            if let Some(w) = workers {
                cfg.workers = w;
            }
            if let Err(e) = cfg.check("command line") {
                eprintln!("stochtower: {e}");
                return ExitCode::from(2);
            }
            let runtime = match tokio::runtime::Builder::new_multi_thread()
                .enable_all()
                .build()
            {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("stochtower: cannot start the runtime: {e}");
                    return ExitCode::FAILURE;
                }
            };
            match runtime.block_on(stochtower::server::serve(cfg)) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("stochtower: {e:#}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Openapi => {
            print!("{}", stochtower::http::openapi::document_json());
            ExitCode::SUCCESS
        }
        Command::Processes => {
            for p in processes::registry() {
                println!("{:<12} {}", p.id(), p.title());
            }
            ExitCode::SUCCESS
        }
    }
}
