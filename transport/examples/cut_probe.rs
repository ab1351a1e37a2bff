//! A minimal reproduction of what a cut link does to the bytes Zenoh delivers, with Zenoh alone
//! (none of this project's framing): `publish` sends payloads whose every 8-byte word says which
//! publisher, which message and which word it is; `subscribe` checks every word of every payload
//! it receives and says, for one that is not as sent, which messages its pieces came from; `both`
//! does both on one session, so that its link is read and written at once.
//! `studies/wire_cuts.sh` runs them through two routers and cuts the link between them in a loop;
//! `studies/tls_race.sh` loads a secure router's links both ways, over TLS and over QUIC.
//!
//!   cargo run --release -p tennis-transport --example cut_probe -- publish --connect E --id 0
//!   cargo run --release -p tennis-transport --example cut_probe -- subscribe --connect E
//!   cargo run --release -p tennis-transport --example cut_probe -- both --config CLIENT.json5 --id 0

use clap::{Parser, Subcommand};
use std::collections::HashMap;
use std::time::{Duration, Instant};
use zenoh::qos::CongestionControl;
use zenoh::Wait;

#[derive(Parser)]
struct Cli {
    #[command(subcommand)]
    role: Role,
    /// The router to connect to.
    #[arg(long, global = true, default_value = "tcp/127.0.0.1:7447")]
    connect: String,
    /// A Zenoh configuration file to open the session with instead (a secure client's: its
    /// endpoint and certificates).
    #[arg(long, global = true)]
    config: Option<std::path::PathBuf>,
    /// Seconds to run (then a summary line, and exit).
    #[arg(long, global = true, default_value_t = 60)]
    seconds: u64,
}

#[derive(Subcommand)]
enum Role {
    /// Publish on `probe/ID` with blocking congestion control, as the actors publish transitions.
    Publish(Publishing),
    /// Subscribe to `probe/**` and check every payload.
    Subscribe(Checking),
    /// Publish and subscribe on one session (everyone else's payloads and its own).
    Both {
        #[command(flatten)]
        publishing: Publishing,
        #[command(flatten)]
        checking: Checking,
    },
}

#[derive(clap::Args)]
struct Publishing {
    #[arg(long)]
    id: u8,
    /// Payload sizes in bytes, taken in turn (a batch of 256 transitions is about 40,000).
    #[arg(long, value_delimiter = ',', default_value = "40000")]
    bytes: Vec<usize>,
    /// Milliseconds between messages.
    #[arg(long, default_value_t = 10)]
    every_ms: u64,
}

#[derive(clap::Args)]
struct Checking {
    /// Print the pieces of at most this many payloads that are not as sent.
    #[arg(long, default_value_t = 20)]
    show: usize,
}

/// Word `i` of message `sequence` from publisher `id`; word 1 holds the payload's length instead.
fn word(id: u8, sequence: u32, i: u32) -> u64 {
    (u64::from(id) << 56) | (u64::from(sequence) << 24) | u64::from(i & 0xff_ffff)
}

fn payload(id: u8, sequence: u32, bytes: usize) -> Vec<u8> {
    let words = bytes.div_ceil(8).max(2);
    let mut out = Vec::with_capacity(words * 8);
    for i in 0..words as u32 {
        let value = if i == 1 { (words * 8) as u64 } else { word(id, sequence, i) };
        out.extend_from_slice(&value.to_le_bytes());
    }
    out
}

/// A run of consecutive words that are the words `first..first + len` of one message as sent.
struct Piece {
    id: u8,
    sequence: u32,
    first: u32,
    len: u32,
}

/// The payload as runs of sent words (word 1, the length, is checked against the whole), or None
/// when it is exactly one message as sent.
fn pieces(bytes: &[u8]) -> Option<Vec<Piece>> {
    let words: Vec<u64> = bytes
        .chunks(8)
        .map(|c| c.iter().rev().fold(0u64, |w, &b| (w << 8) | u64::from(b)))
        .collect();
    let intact = bytes.len().is_multiple_of(8)
        && words.len() >= 2
        && words[1] == bytes.len() as u64
        && words.iter().enumerate().all(|(i, &w)| {
            i == 1 || w == word((words[0] >> 56) as u8, (words[0] >> 24) as u32, i as u32)
        });
    if intact {
        return None;
    }
    let mut runs: Vec<Piece> = Vec::new();
    for (i, &w) in words.iter().enumerate() {
        let (id, sequence, index) = ((w >> 56) as u8, (w >> 24) as u32, (w & 0xff_ffff) as u32);
        match runs.last_mut() {
            Some(run)
                if run.id == id && run.sequence == sequence && run.first + run.len == index =>
            {
                run.len += 1
            }
            Some(run) if i == 1 && w == bytes.len() as u64 => run.len += 1,
            _ => runs.push(Piece { id, sequence, first: index, len: 1 }),
        }
    }
    Some(runs)
}

fn session(cli: &Cli) -> zenoh::Session {
    if let Some(path) = &cli.config {
        let config = zenoh::Config::from_file(path).expect("a readable Zenoh configuration");
        return zenoh::open(config).wait().expect("a session");
    }
    let connect = &cli.connect;
    let config = format!(
        r#"{{ mode: "client", connect: {{ endpoints: ["{connect}"], timeout_ms: {{ client: 60000 }} }},
             listen: {{ endpoints: [] }}, scouting: {{ multicast: {{ enabled: false }} }},
             transport: {{ link: {{ tx: {{ lease: 3000, keep_alive: 3 }} }} }} }}"#
    );
    let config = zenoh::Config::from_json5(&config).expect("a valid configuration");
    zenoh::open(config).wait().expect("a session")
}

fn publish(cli: &Cli, session: &zenoh::Session, publishing: &Publishing) {
    let Publishing { id, bytes: sizes, every_ms } = publishing;
    let (id, every) = (*id, Duration::from_millis(*every_ms));
    let publisher = session
        .declare_publisher(format!("probe/{id}"))
        .congestion_control(CongestionControl::Block)
        .wait()
        .expect("a publisher");
    let end = Instant::now() + Duration::from_secs(cli.seconds);
    let mut sequence = 0u32;
    while Instant::now() < end {
        let bytes = payload(id, sequence, sizes[sequence as usize % sizes.len()]);
        publisher.put(bytes).wait().expect("a put");
        sequence += 1;
        std::thread::sleep(every);
    }
    println!("{{\"role\": \"publish\", \"id\": {id}, \"sent\": {sequence}}}");
}

#[derive(Default)]
struct Tally {
    intact: u64,
    not_as_sent: u64,
    /// Sequences skipped over (lost while the link was down: Zenoh does not keep them).
    skipped: u64,
    /// Sequences that arrived at or below one already seen.
    repeated_or_late: u64,
    last: Option<u32>,
}

fn subscribe(cli: &Cli, session: &zenoh::Session, Checking { show }: &Checking) {
    let show = *show;
    let subscriber = session.declare_subscriber("probe/**").wait().expect("a subscriber");
    let end = Instant::now() + Duration::from_secs(cli.seconds);
    let mut tallies: HashMap<String, Tally> = HashMap::new();
    let mut shown = 0;
    while let Some(left) = end.checked_duration_since(Instant::now()) {
        let Ok(Some(sample)) = subscriber.recv_timeout(left) else { continue };
        let key = sample.key_expr().to_string();
        let bytes = sample.payload().to_bytes();
        let tally = tallies.entry(key.clone()).or_default();
        match pieces(&bytes) {
            None => {
                tally.intact += 1;
                let sequence = (u64::from_le_bytes(bytes[..8].try_into().unwrap()) >> 24) as u32;
                match tally.last {
                    Some(last) if sequence <= last => tally.repeated_or_late += 1,
                    Some(last) => tally.skipped += u64::from(sequence - last - 1),
                    None => {}
                }
                tally.last = Some(tally.last.map_or(sequence, |last| last.max(sequence)));
            }
            Some(runs) => {
                tally.not_as_sent += 1;
                if shown < show {
                    shown += 1;
                    let described: Vec<String> = runs
                        .iter()
                        .map(|p| {
                            format!(
                                "publisher {} message {} words {}..{}",
                                p.id,
                                p.sequence,
                                p.first,
                                p.first + p.len
                            )
                        })
                        .collect();
                    let after = tally.last.map_or("null".to_string(), |last| last.to_string());
                    println!(
                        "{{\"not_as_sent\": {key:?}, \"bytes\": {}, \"after_message\": {after}, \"pieces\": {:?}}}",
                        bytes.len(),
                        described
                    );
                }
            }
        }
    }
    let mut keys: Vec<&String> = tallies.keys().collect();
    keys.sort();
    for key in keys {
        let t = &tallies[key];
        println!(
            "{{\"role\": \"subscribe\", \"key\": {key:?}, \"intact\": {}, \"not_as_sent\": {}, \"skipped\": {}, \"repeated_or_late\": {}}}",
            t.intact, t.not_as_sent, t.skipped, t.repeated_or_late
        );
    }
}

fn main() {
    let cli = Cli::parse();
    let session = session(&cli);
    match &cli.role {
        Role::Publish(publishing) => publish(&cli, &session, publishing),
        Role::Subscribe(checking) => subscribe(&cli, &session, checking),
        Role::Both { publishing, checking } => std::thread::scope(|scope| {
            scope.spawn(|| publish(&cli, &session, publishing));
            subscribe(&cli, &session, checking);
        }),
    }
}
