//! The `stochtower` binary: parse the CLI and call into the library.

use std::io::Read;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use serde_json::Value;
use stochtower::config::Config;
use stochtower::problem::Problem;
use stochtower::processes::{self, ProcessError};
use terminal::Terminal;

mod terminal;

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
        /// Process id (`stochtower processes` lists them).
        process: String,
        /// JSON file with the inputs (`{"inputs": {...}}` or the inputs object itself); `-` reads
        /// standard input.
        inputs: String,
        /// Draw no progress bar (none is drawn either when stderr is not a terminal).
        #[arg(long, short)]
        quiet: bool,
    },
    /// Lists the processes.
    Processes,
    /// Starts the service (OGC API - Processes, dashboard at /) with its solver workers
    /// (`--workers 0`: an API-only node).
    Serve {
        #[command(flatten)]
        node: NodeArgs,
        /// Address to listen on (default 127.0.0.1:8080).
        #[arg(long, env = "STOCHTOWER_BIND")]
        bind: Option<String>,
        /// Serve a non-loopback address with `auth = "none"` (anyone who reaches the port reads
        /// and submits every job); refused without it.
        #[arg(long)]
        allow_unauthenticated: bool,
    },
    /// API keys (`auth = "keys"`), in the database `serve` uses.
    Keys {
        #[command(subcommand)]
        action: KeysAction,
    },
    /// Starts solver workers without the API, on the same database as `serve` nodes.
    Worker {
        #[command(flatten)]
        node: NodeArgs,
        /// Answer GET /healthz on this address (default: no port).
        #[arg(long, env = "STOCHTOWER_HEALTH_BIND")]
        health_bind: Option<String>,
    },
    /// Exits 0 when the node at URL answers its health check with 200 within 3 s, else 1
    /// (for container HEALTHCHECKs: needs no shell).
    Healthcheck {
        /// The health endpoint (http:// only).
        #[arg(default_value = "http://127.0.0.1:8080/healthz")]
        url: String,
    },
    /// Prints the OpenAPI document (regenerate the committed copy with
    /// `cargo run -- openapi > openapi/openapi.json`).
    Openapi,
}

#[derive(clap::Subcommand)]
enum KeysAction {
    /// Makes a key and prints it once (the database keeps its hash and prefix only).
    Create {
        #[command(flatten)]
        node: NodeArgs,
        /// The tenant whose jobs the key submits and reads.
        #[arg(long)]
        tenant: String,
        /// `submit` (submit, read and dismiss the tenant's jobs), `read` (read only) or
        /// `admin` (every tenant's jobs).
        #[arg(long)]
        role: String,
        /// A label for `keys list`.
        #[arg(long)]
        name: Option<String>,
        /// Days until the key expires (default never).
        #[arg(long)]
        expires: Option<f64>,
    },
    /// Lists the keys: prefix, tenant, role, name, dates (never a secret).
    List {
        #[command(flatten)]
        node: NodeArgs,
    },
    /// Revokes a key, given whole or by its prefix (`stk_` and 12 hex digits).
    Revoke {
        #[command(flatten)]
        node: NodeArgs,
        key: String,
    },
}

/// Runs a `keys` action on the configured database.
fn keys_command(action: KeysAction) -> ExitCode {
    use stochtower::jobs::keys::{self, Role};
    let node = match &action {
        KeysAction::Create { node, .. }
        | KeysAction::List { node }
        | KeysAction::Revoke { node, .. } => node,
    };
    let cfg = match node.clone().config() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("stochtower: {e}");
            return ExitCode::from(2);
        }
    };
    let runtime = match tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
    {
        Ok(r) => r,
        Err(e) => {
            eprintln!("stochtower: cannot start the runtime: {e}");
            return ExitCode::FAILURE;
        }
    };
    let outcome: Result<String, String> = runtime.block_on(async {
        let store = stochtower::jobs::Store::open(&cfg.database, 2)
            .await
            .map_err(|e| e.to_string())?;
        let out = match action {
            KeysAction::Create {
                tenant,
                role,
                name,
                expires,
                ..
            } => {
                if !keys::valid_tenant(&tenant) {
                    return Err("--tenant must be 1-64 letters, digits and - _ .".into());
                }
                let role = Role::parse(&role).ok_or("--role must be submit, read or admin")?;
                if expires.is_some_and(|d| !(d.is_finite() && d > 0.0 && d <= 36_500.0)) {
                    return Err("--expires must be from 0 to 36500 days".into());
                }
                if name.as_ref().is_some_and(|n| n.len() > 200) {
                    return Err("--name must be at most 200 characters".into());
                }
                let (key, record) = keys::generate(&tenant, role, name, expires)
                    .map_err(|e| format!("no random source: {e}"))?;
                store.create_key(&record).await.map_err(|e| e.to_string())?;
                eprintln!(
                    "created key {} (tenant {tenant}, role {}); it is shown once, here:",
                    record.prefix,
                    role.as_str()
                );
                format!("{key}\n")
            }
            KeysAction::List { .. } => {
                let list = store.list_keys().await.map_err(|e| e.to_string())?;
                let t =
                    |ms: Option<i64>| ms.map_or("-".to_string(), stochtower::jobs::record::rfc3339);
                let mut out = String::from(
                    "prefix\ttenant\trole\tname\tcreated\texpires\trevoked\tlast_used\n",
                );
                for k in list {
                    out += &format!(
                        "{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\n",
                        k.prefix,
                        k.tenant,
                        k.role,
                        k.name.as_deref().unwrap_or("-"),
                        t(Some(k.created_ms)),
                        t(k.expires_ms),
                        t(k.revoked_ms),
                        t(k.last_used_ms)
                    );
                }
                out
            }
            KeysAction::Revoke { key, .. } => {
                let prefix = keys::prefix_of(&key)
                    .map(str::to_string)
                    .or_else(|| (key.len() == 16 && key.starts_with("stk_")).then(|| key.clone()))
                    .ok_or("give the key or its prefix (stk_ and 12 hex digits)")?;
                if !store.revoke_key(&prefix).await.map_err(|e| e.to_string())? {
                    return Err(format!("no unrevoked key {prefix}"));
                }
                format!(
                    "revoked {prefix}; every node refuses it within {} s\n",
                    stochtower::http::auth::KEY_CACHE.as_secs()
                )
            }
        };
        store.close().await;
        Ok(out)
    });
    match outcome {
        Ok(text) => emit(&text),
        Err(e) => {
            eprintln!("stochtower keys: {e}");
            ExitCode::from(2)
        }
    }
}

/// The settings `serve` and `worker` share.
#[derive(clap::Args, Clone)]
struct NodeArgs {
    /// TOML file overriding config/default.toml (any subset of keys).
    #[arg(long)]
    config: Option<String>,
    /// The database: a SQLite file (default ./stochtower.db) or a postgres:// URL.
    #[arg(long, env = "STOCHTOWER_DATABASE")]
    database: Option<String>,
    /// Solver workers (default one per core; 0: none).
    #[arg(long, env = "STOCHTOWER_WORKERS")]
    workers: Option<usize>,
    /// This node's name in leases and statusInfo (default the host name).
    #[arg(long, env = "STOCHTOWER_NODE")]
    node_name: Option<String>,
    /// `none` or `keys` (config `auth`).
    #[arg(long, env = "STOCHTOWER_AUTH", value_parser = ["none", "keys"])]
    auth: Option<String>,
}

impl NodeArgs {
    /// The configuration: defaults, the file, then the variables and flags.
    fn config(self) -> Result<Config, String> {
        let mut cfg = match self.config.as_deref().map(Config::from_file).transpose() {
            Ok(c) => c.unwrap_or_default(),
            Err(e) => return Err(e.to_string()),
        };
        if let Some(d) = self.database {
            cfg.database = d;
        }
        if let Some(w) = self.workers {
            cfg.workers = Some(w);
        }
        if let Some(n) = self.node_name {
            cfg.node_name = Some(n);
        }
        match self.auth.as_deref() {
            Some("keys") => cfg.auth = stochtower::config::AuthMode::Keys,
            Some("none") => cfg.auth = stochtower::config::AuthMode::None,
            _ => {}
        }
        Ok(cfg)
    }
}

/// Runs a node until SIGTERM/Ctrl-C.
fn run_node(cfg: Config, worker: bool) -> ExitCode {
    init_tracing();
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
    let outcome = if worker {
        runtime.block_on(stochtower::server::worker(cfg))
    } else {
        runtime.block_on(stochtower::server::serve(cfg))
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("stochtower: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// `GET` of an `http://host:port/path` URL with a 3 s budget: `Ok` on a 200.
fn health_check(url: &str) -> Result<(), String> {
    use std::io::Write;
    use std::net::ToSocketAddrs;
    let rest = url
        .strip_prefix("http://")
        .ok_or_else(|| format!("{url}: only http:// URLs"))?;
    let (authority, path) = match rest.find('/') {
        Some(i) => (&rest[..i], &rest[i..]),
        None => (rest, "/healthz"),
    };
    let timeout = std::time::Duration::from_secs(3);
    let addr = authority
        .to_socket_addrs()
        .map_err(|e| format!("{authority}: {e}"))?
        .next()
        .ok_or_else(|| format!("{authority}: no address"))?;
    let mut stream = std::net::TcpStream::connect_timeout(&addr, timeout)
        .map_err(|e| format!("{authority}: {e}"))?;
    stream.set_read_timeout(Some(timeout)).ok();
    stream.set_write_timeout(Some(timeout)).ok();
    write!(
        stream,
        "GET {path} HTTP/1.1\r\nHost: {authority}\r\nConnection: close\r\n\r\n"
    )
    .map_err(|e| e.to_string())?;
    let mut head = [0u8; 64];
    let n = stream.read(&mut head).map_err(|e| e.to_string())?;
    let line = String::from_utf8_lossy(&head[..n]);
    let status = line.split(' ').nth(1).unwrap_or("");
    if status == "200" {
        Ok(())
    } else {
        Err(format!(
            "{url}: {}",
            line.lines().next().unwrap_or("no answer")
        ))
    }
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
        Command::Run {
            process,
            inputs,
            quiet,
        } => {
            let inputs = match read_inputs(&inputs) {
                Ok(v) => v,
                Err(p) => return fail(&p, 2),
            };
            let terminal =
                Terminal::new(!quiet && std::io::IsTerminal::is_terminal(&std::io::stderr()));
            let outcome = processes::run_to_completion(&process, &inputs, &terminal);
            terminal.finish();
            match outcome {
                Err(ProcessError::Cancelled) if terminal.was_interrupted() => {
                    eprintln!("stochtower: cancelled by Ctrl-C; no results");
                    ExitCode::from(terminal::INTERRUPTED)
                }
                Ok(results) => emit(&format!(
                    "{}\n",
                    serde_json::to_string_pretty(&results).expect("JSON value serialises")
                )),
                Err(
                    e @ (ProcessError::InvalidInputs(_)
                    | ProcessError::LimitExceeded { .. }
                    | ProcessError::UnknownProcess { .. }),
                ) => fail(&e.to_problem(), 2),
                Err(e) => fail(&e.to_problem(), 1),
            }
        }
        Command::Keys { action } => keys_command(action),
        Command::Serve {
            node,
            bind,
            allow_unauthenticated,
        } => match node.config() {
            Ok(mut cfg) => {
                if let Some(b) = bind {
                    cfg.bind = b;
                }
                if let Some(why) = cfg.exposure(allow_unauthenticated) {
                    eprintln!("stochtower: {why}");
                    return ExitCode::from(2);
                }
                run_node(cfg, false)
            }
            Err(e) => {
                eprintln!("stochtower: {e}");
                ExitCode::from(2)
            }
        },
        Command::Worker { node, health_bind } => match node.config() {
            Ok(mut cfg) => {
                if let Some(h) = health_bind {
                    cfg.health_bind = Some(h);
                }
                run_node(cfg, true)
            }
            Err(e) => {
                eprintln!("stochtower: {e}");
                ExitCode::from(2)
            }
        },
        Command::Healthcheck { url } => match health_check(&url) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("stochtower healthcheck: {e}");
                ExitCode::FAILURE
            }
        },
        Command::Openapi => emit(&stochtower::http::openapi::document_json()),
        Command::Processes => emit(
            &processes::registry()
                .iter()
                .map(|p| format!("{:<12} {}\n", p.id(), p.title()))
                .collect::<String>(),
        ),
    }
}

/// Writes `text` to standard output. A reader that closed the pipe early (`… | head`) ends the
/// command quietly with 141 (128 + SIGPIPE, as a shell reports a tool the signal stopped), not
/// with a panic; any other write error is reported.
fn emit(text: &str) -> ExitCode {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::from(141),
        Err(e) => {
            eprintln!("stochtower: cannot write the output: {e}");
            ExitCode::FAILURE
        }
    }
}
