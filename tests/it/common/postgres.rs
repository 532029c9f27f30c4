//! A real PostgreSQL for the tests, from the machine's PostgreSQL binaries (Debian's
//! `postgresql` package; `.ci/run` installs it when missing).
//!
//! - [`database`]: a fresh database per test on one server per test process: the server named
//!   by `STOCHTOWER_TEST_POSTGRES` (a URL whose user may create databases; `.ci/run` starts one),
//!   else a private cluster started here on first use and stopped when this process exits.
//! - [`Cluster`]: a private cluster a test may stop and start again (outages).
//!
//! As root (CI containers) the server runs as the `postgres` user the package creates: the
//! server refuses to run as root.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::OnceLock;

use sqlx::Connection;

/// The directory holding `initdb`, `pg_ctl` and `postgres`.
fn bin_dir() -> PathBuf {
    let mut candidates: Vec<PathBuf> = Vec::new();
    if let Ok(dir) = std::env::var("STOCHTOWER_PG_BIN") {
        candidates.push(dir.into());
    }
    if let Ok(entries) = std::fs::read_dir("/usr/lib/postgresql") {
        let mut versions: Vec<PathBuf> = entries.flatten().map(|e| e.path().join("bin")).collect();
        versions.sort();
        candidates.extend(versions.into_iter().rev());
    }
    if let Ok(path) = std::env::var("PATH") {
        candidates.extend(std::env::split_paths(&path));
    }
    candidates
        .into_iter()
        .find(|d| d.join("initdb").is_file() && d.join("pg_ctl").is_file())
        .expect(
            "PostgreSQL's server binaries (initdb, pg_ctl) are needed by the PostgreSQL tests: \
             install Debian's `postgresql` package (.ci/run does), or set STOCHTOWER_PG_BIN, or \
             point STOCHTOWER_TEST_POSTGRES at a server",
        )
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
        .unwrap_or(false)
}

/// `program args…`, as the `postgres` user when we are root.
fn pg_command(program: &Path) -> Command {
    if is_root() {
        let mut c = Command::new("runuser");
        c.args(["-u", "postgres", "--"]).arg(program);
        c
    } else {
        Command::new(program)
    }
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// A private PostgreSQL cluster in a temporary folder on a loopback port.
pub struct Cluster {
    pub dir: PathBuf,
    pub port: u16,
    bin: PathBuf,
    running: bool,
    durable: bool,
}

impl Cluster {
    /// `initdb` (trust auth) and start without fsync (tests: no OS crash is simulated).
    pub fn start() -> Self {
        Self::start_with(false)
    }

    /// `initdb` and start; `durable`: PostgreSQL's defaults (fsync, full-page writes), as a
    /// production server runs, for benchmarks.
    pub fn start_with(durable: bool) -> Self {
        static N: AtomicU32 = AtomicU32::new(0);
        let bin = bin_dir();
        let dir = std::env::temp_dir().join(format!(
            "stochtower-pg-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::SeqCst)
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        if is_root() {
            let ok = Command::new("chown")
                .args(["-R", "postgres"])
                .arg(&dir)
                .status()
                .map(|s| s.success())
                .unwrap_or(false);
            assert!(ok, "chown of {} to postgres failed", dir.display());
        }
        let out = pg_command(&bin.join("initdb"))
            .arg("-D")
            .arg(dir.join("data"))
            .args(["-A", "trust", "-U", "postgres", "-E", "UTF8", "--no-sync"])
            .stdin(Stdio::null())
            .output()
            .expect("initdb runs");
        assert!(
            out.status.success(),
            "initdb failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut cluster = Self {
            dir,
            port: free_port(),
            bin,
            running: false,
            durable,
        };
        cluster.resume();
        cluster
    }

    /// The URL of database `name`.
    pub fn url(&self, name: &str) -> String {
        format!("postgres://postgres@127.0.0.1:{}/{name}", self.port)
    }

    /// Starts (again) on the same port, waiting until it accepts connections.
    pub fn resume(&mut self) {
        let status = pg_command(&self.bin.join("pg_ctl"))
            .arg("-D")
            .arg(self.dir.join("data"))
            .arg("-o")
            .arg(format!(
                // Tests: fsync off (no OS crash is simulated); synchronous_commit stays on, as in
                // production: an immediate stop must not lose a commit a client was told of.
                "-p {} -k {} -c listen_addresses=127.0.0.1 -c max_connections=300 {}",
                self.port,
                self.dir.display(),
                if self.durable {
                    ""
                } else {
                    "-c fsync=off -c full_page_writes=off"
                }
            ))
            .arg("-l")
            .arg(self.dir.join("log"))
            .args(["-w", "-t", "60", "start"])
            .stdout(Stdio::null())
            .status()
            .expect("pg_ctl runs");
        assert!(
            status.success(),
            "pg_ctl start failed; see {}",
            self.dir.join("log").display()
        );
        self.running = true;
    }

    /// Stops the server at once (`-m immediate`: connections drop as in a crash).
    pub fn halt(&mut self) {
        let _ = pg_command(&self.bin.join("pg_ctl"))
            .arg("-D")
            .arg(self.dir.join("data"))
            .args(["-m", "immediate", "-w", "stop"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status();
        self.running = false;
    }

    /// A fresh, empty database on this cluster; its URL.
    pub async fn create_database(&self) -> String {
        create_database_at(&self.url("postgres")).await
    }

    /// Keeps the server after this process exits? No: a watchdog stops it when `pid` is gone
    /// (for the process-wide cluster, whose `Drop` never runs).
    fn watch(&self, pid: u32) {
        let pg_ctl = self.bin.join("pg_ctl");
        let data = self.dir.join("data");
        let stop = if is_root() {
            format!(
                "runuser -u postgres -- {} -D {} -m immediate stop",
                pg_ctl.display(),
                data.display()
            )
        } else {
            format!(
                "{} -D {} -m immediate stop",
                pg_ctl.display(),
                data.display()
            )
        };
        let script = format!(
            "while kill -0 {pid} 2>/dev/null; do sleep 1; done; {stop} >/dev/null 2>&1; rm -rf {}",
            self.dir.display()
        );
        let _ = Command::new("setsid")
            .args(["sh", "-c", &script])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn();
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        if self.running {
            self.halt();
        }
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

async fn create_database_at(admin_url: &str) -> String {
    static N: AtomicU32 = AtomicU32::new(0);
    let name = format!(
        "st_{}_{}_{}",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst),
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .subsec_micros()
    );
    let mut conn = sqlx::PgConnection::connect(admin_url)
        .await
        .unwrap_or_else(|e| panic!("connecting to {admin_url}: {e}"));
    sqlx::raw_sql(sqlx::AssertSqlSafe(format!("CREATE DATABASE {name}")))
        .execute(&mut conn)
        .await
        .expect("CREATE DATABASE");
    let _ = conn.close().await;
    match admin_url.rsplit_once('/') {
        Some((server, _)) => format!("{server}/{name}"),
        None => panic!("{admin_url}: no database part"),
    }
}

/// A fresh database for one test; see the module documentation for which server.
pub async fn database() -> String {
    if let Ok(url) = std::env::var("STOCHTOWER_TEST_POSTGRES") {
        return create_database_at(&url).await;
    }
    static SHARED: OnceLock<Cluster> = OnceLock::new();
    let cluster = SHARED.get_or_init(|| {
        let c = Cluster::start();
        c.watch(std::process::id());
        c
    });
    cluster.create_database().await
}
