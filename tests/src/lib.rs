//! The end-to-end harness: starts the real binaries (built by `cargo build --release --bins`,
//! which `launch/test.sh` runs first) on 127.0.0.1, each with its log in a scratch directory;
//! stops them by pid; waits on conditions with deadlines, so every test ends by itself; and an
//! observer session that reads what the processes publish.

use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};
use tennis_protocol::{encode, receive, Keys, LearnerStatus, Message};
use tennis_transport::{open_session_blocking, ZenohArgs};
use zenoh::handlers::RingChannel;
use zenoh::Wait;

/// How long any one wait in a test may take before the test fails.
pub const DEADLINE: Duration = Duration::from_secs(120);

/// A binary of this workspace, next to the test executable's `deps/` directory.
pub fn binary(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("the test executable's path");
    let path = exe.parent().and_then(Path::parent).expect("target/<profile>/deps").join(name);
    assert!(
        path.exists(),
        "{} is missing: build the binaries first (`cargo build --release --bins`, as launch/test.sh does)",
        path.display()
    );
    path
}

/// A loopback endpoint on a port that was free a moment ago.
pub fn free_endpoint() -> String {
    let port = TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    format!("tcp/127.0.0.1:{port}")
}

/// A scratch directory for one test's runs and logs.
pub fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tennis-e2e-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A process this test started; stopped by its pid when dropped.
pub struct Process {
    pub name: String,
    child: Child,
    log: PathBuf,
    status: Option<ExitStatus>,
}

impl Process {
    /// Starts `binary args...`, with stdout and stderr into `<dir>/<name>.log`.
    pub fn start(dir: &Path, name: &str, binary_name: &str, args: &[&str]) -> Process {
        Process::start_with(dir, name, Command::new(binary(binary_name)).args(args))
    }

    /// Starts a prepared command (for one run through a wrapper such as `ip netns exec`).
    pub fn start_with(dir: &Path, name: &str, command: &mut Command) -> Process {
        let log = dir.join(format!("{name}.log"));
        let file = std::fs::File::create(&log).unwrap();
        // A command that sets (or removes) RUST_LOG itself keeps its choice.
        if !command.get_envs().any(|(key, _)| key == "RUST_LOG") {
            command.env("RUST_LOG", "info,zenoh=warn");
        }
        let child = command
            .stdout(file.try_clone().unwrap())
            .stderr(file)
            .stdin(Stdio::null())
            .spawn()
            .unwrap_or_else(|e| panic!("starting {name}: {e}"));
        Process { name: name.to_string(), child, log, status: None }
    }

    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    pub fn log(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }

    /// Waits until the log holds `needle`.
    pub fn wait_for_log(&self, needle: &str) -> String {
        wait_until(&format!("{} to log {needle:?}", self.name), || {
            let log = self.log();
            log.contains(needle).then_some(log)
        })
    }

    /// Sends SIGTERM (a shutdown request) to this process by its pid.
    pub fn terminate(&self) {
        let sent = Command::new("kill").arg("-TERM").arg(self.pid().to_string()).status();
        assert!(sent.is_ok_and(|s| s.success()), "kill -TERM {}", self.pid());
    }

    /// SIGKILL: the process dies without any chance to finish.
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        self.status = self.child.wait().ok();
    }

    /// Whether the process has exited (its status is kept for `wait`).
    pub fn exited(&mut self) -> bool {
        if self.status.is_none() {
            self.status = self.child.try_wait().ok().flatten();
        }
        self.status.is_some()
    }

    /// Waits for the process to exit; fails the test past the deadline.
    pub fn wait(&mut self) -> ExitStatus {
        if let Some(status) = self.status {
            return status;
        }
        let name = self.name.clone();
        let status =
            wait_until(&format!("{name} to exit"), || self.child.try_wait().ok().flatten());
        self.status = Some(status);
        status
    }

    /// Waits for a clean exit, showing the log if it was not.
    pub fn wait_success(&mut self) {
        let status = self.wait();
        assert!(status.success(), "{} exited with {status}:\n{}", self.name, self.log());
    }
}

impl Drop for Process {
    fn drop(&mut self) {
        if self.status.is_none() && self.child.try_wait().ok().flatten().is_none() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// Polls `condition` every 20 ms until it yields a value; panics at the deadline.
pub fn wait_until<T>(what: &str, mut condition: impl FnMut() -> Option<T>) -> T {
    let started = Instant::now();
    loop {
        if let Some(value) = condition() {
            return value;
        }
        assert!(started.elapsed() < DEADLINE, "timed out after {DEADLINE:?} waiting for {what}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The lines of a JSON-lines file (empty if it does not exist yet).
pub fn lines(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .map(|text| text.lines().map(String::from).collect())
        .unwrap_or_default()
}

/// A session of the test's own, connected to the learner: it reads the learner's status and
/// publishes whatever a test wants to throw at it.
pub struct Observer {
    session: zenoh::Session,
    keys: Keys,
    run_id: String,
    status: zenoh::pubsub::Subscriber<zenoh::handlers::RingChannelHandler<zenoh::sample::Sample>>,
}

impl Observer {
    pub fn connect(endpoint: &str, run_id: &str) -> Observer {
        Observer::open(&ZenohArgs::connecting(endpoint), run_id)
    }

    /// An observer whose session is built from these options (a configuration file with a
    /// certificate, say).
    pub fn open(zenoh: &ZenohArgs, run_id: &str) -> Observer {
        let session = open_session_blocking(zenoh).expect("an observer session");
        let keys = Keys::new(run_id).unwrap();
        let status = session
            .declare_subscriber(keys.learner_status())
            .with(RingChannel::new(1))
            .wait()
            .unwrap();
        Observer { session, keys, run_id: run_id.to_string(), status }
    }

    pub fn keys(&self) -> &Keys {
        &self.keys
    }

    pub fn session(&self) -> &zenoh::Session {
        &self.session
    }

    /// Waits for a learner status that satisfies `condition`.
    pub fn learner_status(&self, condition: impl Fn(&LearnerStatus) -> bool) -> LearnerStatus {
        wait_until("a learner status", || {
            let sample = self.status.try_recv().ok().flatten()?;
            match receive(&sample.payload().to_bytes(), &self.run_id) {
                Ok(Message::LearnerStatus(status)) if condition(&status) => Some(status),
                _ => None,
            }
        })
    }

    /// Publishes raw bytes on a key, blocking under congestion like an actor.
    pub fn put_bytes(&self, key: &str, bytes: Vec<u8>) {
        self.session
            .put(key, bytes)
            .congestion_control(zenoh::qos::CongestionControl::Block)
            .wait()
            .unwrap();
    }

    pub fn put(&self, key: &str, message: &Message) {
        self.put_bytes(key, encode(message));
    }
}

/// A process's resident memory in MiB from /proc: (now, peak), None once it has gone.
pub fn resident_mib(pid: u32) -> Option<(f64, f64)> {
    let text = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let kib = |key: &str| -> Option<f64> {
        let value = text.lines().find_map(|l| l.strip_prefix(key))?;
        value.trim().trim_end_matches("kB").trim().parse::<f64>().ok()
    };
    Some((kib("VmRSS:")? / 1024.0, kib("VmHWM:")? / 1024.0))
}

/// Short matches keep the tests quick: each is truncated after this many agent shots.
pub const MAX_STEPS: &str = "120";

/// One test's run: its scratch directory, run id and the learner's endpoint.
pub struct Run {
    pub dir: PathBuf,
    pub run_id: String,
    pub endpoint: String,
}

impl Run {
    pub fn new(test: &str) -> Run {
        Run { dir: scratch(test), run_id: format!("e2e-{test}"), endpoint: free_endpoint() }
    }

    pub fn run_dir(&self) -> PathBuf {
        self.dir.join("runs").join(&self.run_id)
    }

    pub fn learner_args(&self, matches: u64, extra: &[&str]) -> Vec<String> {
        let mut args: Vec<String> = [
            "run",
            "--run-id",
            &self.run_id,
            "--runs-dir",
            self.dir.join("runs").to_str().unwrap(),
            "--listen",
            &self.endpoint,
            "--matches",
            &matches.to_string(),
            "--max-steps",
            MAX_STEPS,
            "--status-every",
            "0.5",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        args.extend(extra.iter().map(|s| s.to_string()));
        args
    }

    pub fn learner(&self, name: &str, matches: u64, extra: &[&str]) -> Process {
        let args = self.learner_args(matches, extra);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        Process::start(&self.dir, name, "tennis-learner", &args)
    }

    /// A serving learner and an observer known to be connected to it (it has had a status), so
    /// a short run cannot end before the observer hears from it.
    pub fn observed_learner(&self, matches: u64) -> (Process, Observer) {
        let learner = self.learner("learner", matches, &[]);
        learner.wait_for_log("serving");
        let observer = Observer::connect(&self.endpoint, &self.run_id);
        observer.learner_status(|_| true);
        (learner, observer)
    }

    pub fn actor_args(&self, id: &str, endpoint: &str) -> Vec<String> {
        let args = ["--run-id", &self.run_id, "--actor-id", id, "--connect", endpoint];
        let mut args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        args.extend(["--lockstep", "4", "--status-every", "1"].iter().map(|s| s.to_string()));
        args
    }

    pub fn actor(&self, log_name: &str, id: &str) -> Process {
        let args = self.actor_args(id, &self.endpoint);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        Process::start(&self.dir, log_name, "tennis-actor", &args)
    }

    /// An evaluator following the run (`watch`) through `zenoh` (its connection flags), sweeping
    /// 8 matches at skill 0.5 every `every_updates` updates.
    pub fn evaluator(&self, zenoh: &[&str], every_updates: u64) -> Process {
        let runs_dir = self.dir.join("runs");
        let mut args =
            vec!["watch", "--run-id", &self.run_id, "--runs-dir", runs_dir.to_str().unwrap()];
        args.extend_from_slice(zenoh);
        let every = every_updates.to_string();
        args.extend(["--skills", "0.5", "--matches", "8", "--every-updates", &every]);
        Process::start(&self.dir, "evaluator", "tennis-evaluator", &args)
    }

    pub fn train_log(&self) -> Vec<String> {
        lines(&self.run_dir().join("train.jsonl"))
    }
}

/// The value of `name=` (or `name: `) in a log line.
pub fn field(log: &str, name: &str) -> Option<f64> {
    [format!("{name}="), format!("{name}: ")].iter().find_map(|key| {
        let start = log.rfind(key.as_str())? + key.len();
        let value: String = log[start..]
            .chars()
            .skip_while(|c| *c == '"')
            .take_while(|c| c.is_ascii_digit() || *c == '.' || *c == 'e' || *c == '-')
            .collect();
        value.parse().ok()
    })
}

/// A count in a `Debug`-printed report: the number after `name: ` in the last line holding it
/// (an actor's `ActorReport`, say).
pub fn reported(log: &str, name: &str) -> u64 {
    let key = format!("{name}: ");
    let start = log.rfind(&key).unwrap_or_else(|| panic!("no {key:?} in:\n{log}")) + key.len();
    log[start..].chars().take_while(char::is_ascii_digit).collect::<String>().parse().unwrap()
}

pub fn match_indices(train_log: &[String]) -> Vec<u64> {
    train_log
        .iter()
        .map(|line| field(&line.replace(':', "="), "\"match\"").expect("a match index") as u64)
        .collect()
}

/// Runs `ip` with arguments; true when it succeeded.
pub fn ip(args: &[&str]) -> bool {
    Command::new("ip").args(args).status().is_ok_and(|s| s.success())
}

/// A network namespace joined to this one by a veth pair of its own (a "host" of a test's
/// cluster, subnet 10.213.<index>.0/30); removed when dropped.
pub struct Namespace {
    pub name: String,
    /// The host's end of the veth pair, and the namespace's.
    pub host_link: String,
    pub peer_link: String,
    /// This side's address on the pair (the namespace's is the next one).
    pub host_address: String,
}

/// Whether this process runs as root (network namespaces need it).
fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|out| String::from_utf8_lossy(&out.stdout).trim() == "0")
}

impl Namespace {
    /// Namespace number `index` of this test process. None where this does not run as root (or
    /// has no `ip`).
    pub fn create(index: u8) -> Option<Namespace> {
        if !is_root() {
            return None;
        }
        let id = std::process::id() % 100_000;
        let peer = format!("te{id}n{index}");
        let ns = Namespace {
            name: format!("tennis-e2e-{id}-{index}"),
            host_link: format!("te{id}h{index}"),
            peer_link: peer.clone(),
            host_address: format!("10.213.{index}.1"),
        };
        let steps: [&[&str]; 8] = [
            &["netns", "add", &ns.name],
            &["link", "add", &ns.host_link, "type", "veth", "peer", "name", &peer],
            &["link", "set", &peer, "netns", &ns.name],
            &["addr", "add", &format!("{}/30", ns.host_address), "dev", &ns.host_link],
            &["link", "set", &ns.host_link, "up"],
            &["-n", &ns.name, "addr", "add", &format!("10.213.{index}.2/30"), "dev", &peer],
            &["-n", &ns.name, "link", "set", &peer, "up"],
            &["-n", &ns.name, "link", "set", "lo", "up"],
        ];
        steps.iter().all(|args| ip(args)).then_some(ns)
    }

    /// A command that runs `program` inside the namespace.
    pub fn exec(&self, program: &Path) -> Command {
        let mut command = Command::new("ip");
        command.args(["netns", "exec", &self.name]).arg(program);
        command
    }

    /// Takes the host's end of the veth pair down or up again.
    pub fn set_link(&self, up: bool) {
        let state = if up { "up" } else { "down" };
        assert!(ip(&["link", "set", &self.host_link, state]), "ip link set {state}");
    }

    /// Bytes through the pair so far, from this side's counters: (sent into the namespace,
    /// received from it).
    pub fn link_bytes(&self) -> (u64, u64) {
        let counter = |name: &str| {
            let path = format!("/sys/class/net/{}/statistics/{name}", self.host_link);
            std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("{path}: {e}"))
                .trim()
                .parse::<u64>()
                .unwrap_or_else(|e| panic!("{path}: {e}"))
        };
        (counter("tx_bytes"), counter("rx_bytes"))
    }
}

impl Drop for Namespace {
    fn drop(&mut self) {
        ip(&["link", "del", &self.host_link]);
        ip(&["netns", "del", &self.name]);
    }
}
