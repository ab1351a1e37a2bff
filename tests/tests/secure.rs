//! Roles bound to certificates, with real processes: a `tennis-router` with mutual TLS (over QUIC) and access
//! control (the configuration `launch/zenoh/secure.sh` writes), a learner and an actor as its
//! clients, and intruders: a client without a certificate, one with a certificate of another CA,
//! an actor's certificate that publishes a weight snapshot, offers it to weight queries and puts
//! another actor's transitions, and the evaluator's certificate that puts transitions. None of
//! them gets in or gets through; the learner's counters show nothing of theirs was added; the
//! router logs each refusal. And the host topology made secure: a host puts only its own actors'
//! keys; and self-play's league reaches its actors through the secure router.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;
use tennis_e2e::*;
use tennis_protocol::{receive, Message, TransitionBatch};
use tennis_transport::ZenohArgs;
use zenoh::Wait;

/// A version no learner of this short run reaches: the forged snapshot's mark.
const FORGED_VERSION: u64 = 1 << 40;

/// Runs `launch/zenoh/secure.sh` for a fresh CA and the configurations of one run (`mode`:
/// nothing, or `--hosts` for the host topology, `actors` then being hosts).
fn secure_configs_of(mode: &[&str], dir: &Path, endpoint: &str, actors: &[&str]) -> PathBuf {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../launch/zenoh/secure.sh");
    let mut command = Command::new("bash");
    let made = command.arg(script).args(mode).arg(dir).arg(endpoint).args(actors).output();
    let made = made.expect("bash runs launch/zenoh/secure.sh");
    assert!(made.status.success(), "secure.sh: {}", String::from_utf8_lossy(&made.stderr));
    dir.to_path_buf()
}

fn secure_configs(dir: &Path, endpoint: &str, actors: &[&str]) -> PathBuf {
    secure_configs_of(&[], dir, endpoint, actors)
}

/// A client configuration that trusts `ca` and presents `identity` (certificate and key), if any;
/// it gives up connecting after 3 s.
fn client_config(
    dir: &Path,
    name: &str,
    endpoint: &str,
    ca: &Path,
    identity: Option<(&Path, &Path)>,
) -> ZenohArgs {
    let mtls = identity.map_or(String::new(), |(cert, key)| {
        format!(
            "enable_mtls: true, connect_certificate: {:?}, connect_private_key: {:?},",
            cert.display().to_string(),
            key.display().to_string()
        )
    });
    let text = format!(
        "{{ mode: \"client\", connect: {{ endpoints: [{endpoint:?}], timeout_ms: {{ client: 3000 }} }},
           transport: {{ link: {{ tls: {{ root_ca_certificate: {:?}, {mtls} }} }} }} }}",
        ca.display().to_string()
    );
    let path = dir.join(format!("{name}.json5"));
    std::fs::write(&path, text).unwrap();
    ZenohArgs { config: Some(path), ..ZenohArgs::default() }
}

/// A process's arguments with `--config FILE` (a client of the router) in place of `flag ENDPOINT`.
fn through_router(mut args: Vec<String>, flag: &str, config: &Path) -> Vec<String> {
    let at = args.iter().position(|a| a == flag).unwrap_or_else(|| panic!("no {flag}"));
    args[at] = "--config".into();
    args[at + 1] = config.display().to_string();
    args
}

fn with_config(path: PathBuf) -> ZenohArgs {
    ZenohArgs { config: Some(path), ..ZenohArgs::default() }
}

/// The router's log lines that record a put of `session` on `key` denied: the decision, which
/// names the certificate, and a line for each later put the decision is applied to again (Zenoh
/// caches it for a key the session has declared).
fn denials(router: &Process, session: &zenoh::Session, common_name: &str, key: &str) -> usize {
    let denied = format!("is unauthorized to Put (ingress) on {key}");
    let decided = format!("{} on Interface(lo)+CertCommonName({common_name})+", session.zid());
    let cached = format!("Using cached result: {} ", session.zid());
    let log = router.log();
    let lines: Vec<&str> = log.lines().filter(|l| l.ends_with(&denied)).collect();
    if !lines.iter().any(|l| l.contains(&decided)) {
        return 0;
    }
    lines.iter().filter(|l| l.contains(&decided) || l.contains(&cached)).count()
}

#[test]
fn roles_are_bound_to_certificates_and_intruders_get_nothing_in_or_through() {
    let run = Run::new("secure");
    let endpoint = run.endpoint.replacen("tcp/", "quic/", 1);
    let certs = secure_configs(&run.dir.join("certs"), &endpoint, &["actor-1", "actor-2"]);
    let other_ca = secure_configs(&run.dir.join("other-ca"), &endpoint, &["actor-1"]);

    let router = Process::start_with(
        &run.dir,
        "router",
        Command::new(binary("tennis-router"))
            .env_remove("RUST_LOG")
            .arg("--config")
            .arg(certs.join("router.json5")),
    );
    router.wait_for_log("routing");
    let args = through_router(run.learner_args(48, &[]), "--listen", &certs.join("learner.json5"));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let mut learner = Process::start(&run.dir, "learner", "tennis-learner", &args);
    learner.wait_for_log("serving");

    // The evaluator's certificate: it may follow the learner (status, weights, flow).
    let evaluator = Observer::open(&with_config(certs.join("evaluator.json5")), &run.run_id);
    evaluator.learner_status(|_| true);
    let keys = evaluator.keys().clone();
    let weights = evaluator.session().declare_subscriber(keys.weights()).wait().unwrap();
    let flow = evaluator.session().declare_subscriber(keys.all_acknowledgements()).wait().unwrap();

    // No certificate, a certificate of another CA, a client that trusts another CA: the QUIC
    // link's TLS handshake fails, so they cannot even open a session (nothing to get, nowhere to
    // put), and the router logs why: its own refusal, or the client's closing the connection
    // (Zenoh writes it as a warning with a hint about open files that does not apply here).
    let (ca, foreign_ca) = (certs.join("ca.pem"), other_ca.join("ca.pem"));
    let foreign = (other_ca.join("actor-1.pem"), other_ca.join("actor-1-key.pem"));
    let foreign = Some((foreign.0.as_path(), foreign.1.as_path()));
    for (name, trusted, identity, logged) in [
        ("no-certificate", &ca, None, "reason: \"peer sent no certificates\""),
        ("another-ca", &ca, foreign, "reason: \"invalid peer certificate: UnknownIssuer\""),
        (
            "trusting-another-ca",
            &foreign_ca,
            foreign,
            "reason: b\"invalid peer certificate: UnknownIssuer\"",
        ),
    ] {
        let intruder = client_config(&run.dir, name, &endpoint, trusted, identity);
        assert!(
            tennis_transport::open_session_blocking(&intruder).is_err(),
            "{name}: opened a session through the router"
        );
        let log = router.log();
        assert!(log.contains(logged), "{name}: the router did not log {logged:?}:\n{log}");
    }

    // The real actor trains; intruders with valid certificates act beside it.
    let actor_args = run.actor_args("actor-1", &endpoint);
    let actor_args = through_router(actor_args, "--connect", &certs.join("actor-1.json5"));
    let actor_args: Vec<&str> = actor_args.iter().map(String::as_str).collect();
    let mut actor = Process::start(&run.dir, "actor-1", "tennis-actor", &actor_args);
    actor.wait_for_log("first weights");

    let snapshot = wait_until("the learner's weights by query", || {
        let replies = evaluator.session().get(keys.weights()).wait().ok()?;
        let reply = replies.recv_timeout(Duration::from_secs(2)).ok().flatten()?;
        match receive(&reply.result().ok()?.payload().to_bytes(), &run.run_id) {
            Ok(Message::Weights(snapshot)) => Some(snapshot),
            _ => None,
        }
    });
    let mut forged = snapshot.clone();
    forged.version = FORGED_VERSION;
    forged.training_over = true;
    // actor-1's certificate: a weight snapshot that would stop every actor, and batches under
    // actor-2's id. The evaluator's certificate: batches of its own.
    let actor_cert = Observer::open(&with_config(certs.join("actor-1.json5")), &run.run_id);
    let batch = |id: &str| Message::Transitions(TransitionBatch::first_serves(&run.run_id, id, 8));
    // actor-1's certificate also offers to answer weight queries with the forged snapshot.
    let forged_bytes = tennis_protocol::encode(&Message::Weights(forged.clone()));
    let _forged_answers = actor_cert
        .session()
        .declare_queryable(keys.weights())
        .callback(move |query| {
            let _ = query.reply(query.key_expr().clone(), forged_bytes.clone()).wait();
        })
        .wait()
        .unwrap();
    let mut answered = Vec::new();
    for _ in 0..20 {
        actor_cert.put(&keys.weights(), &Message::Weights(forged.clone()));
        actor_cert.put(&keys.transitions("actor-2").unwrap(), &batch("actor-2"));
        evaluator.put(&keys.transitions("evaluator").unwrap(), &batch("evaluator"));
        // Every queryable asked, not only the best matching one.
        let all = zenoh::query::QueryTarget::All;
        let replies = evaluator.session().get(keys.weights()).target(all).wait().unwrap();
        while let Ok(reply) = replies.recv() {
            if let Ok(Message::Weights(snapshot)) =
                receive(&reply.result().unwrap().payload().to_bytes(), &run.run_id)
            {
                answered.push(snapshot.version);
            }
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(!answered.is_empty(), "no weight query was answered");
    assert!(!answered.contains(&FORGED_VERSION), "a forged answer reached the evaluator's query");
    actor.wait_success();
    learner.wait_success();

    // Nothing forged reached the evaluator or the actor; real snapshots did.
    let mut versions = Vec::new();
    while let Ok(Some(sample)) = weights.try_recv() {
        if let Ok(Message::Weights(snapshot)) = receive(&sample.payload().to_bytes(), &run.run_id) {
            versions.push(snapshot.version);
        }
    }
    assert!(!versions.is_empty(), "the evaluator got no snapshot at all");
    assert!(!versions.contains(&FORGED_VERSION), "a forged snapshot reached the evaluator");
    let actor_log = actor.log();
    assert!(!actor_log.contains(&format!("policy_version={FORGED_VERSION}")), "{actor_log}");
    // The learner took in exactly the batches it acknowledged to the real actor (all it sent but
    // its last ones, sent once the run was over), from no one else (it counts the actors it took
    // a batch from, and acknowledges each on its own key), and rejected nothing.
    let learner_log = learner.log();
    let received = field(&learner_log, "transitions").expect("the learner's transitions") as u64;
    let acknowledged = reported(&actor_log, "transitions_acknowledged");
    let waiting = reported(&actor_log, "transitions_unacknowledged");
    assert_eq!(acknowledged + waiting, reported(&actor_log, "steps"), "{actor_log}");
    assert_eq!(received, acknowledged, "transitions the learner took vs acknowledged to actor-1");
    assert_eq!(field(&learner_log, "actors_seen"), Some(1.0), "{learner_log}");
    assert!(!learner_log.contains("rejected={\""), "the learner rejected something: {learner_log}");
    let mut listed = std::collections::BTreeSet::new();
    while let Ok(Some(sample)) = flow.try_recv() {
        if let Ok(Message::Flow(signal)) = receive(&sample.payload().to_bytes(), &run.run_id) {
            listed.extend(signal.received.into_keys());
        }
    }
    assert_eq!(listed.into_iter().collect::<Vec<_>>(), ["actor-1"], "actors acknowledged");

    // Each denial is in the router's log, with the certificate it was made to.
    let run_keys = format!("tennis/{}", run.run_id);
    for (subject, session, key) in [
        ("actor-1", actor_cert.session(), format!("{run_keys}/weights")),
        ("actor-1", actor_cert.session(), format!("{run_keys}/transitions/actor-2")),
        ("evaluator", evaluator.session(), format!("{run_keys}/transitions/evaluator")),
    ] {
        let count = denials(&router, session, subject, &key);
        assert!(count >= 10, "{count} denials of {subject}'s 20 puts on {key} in the router's log");
    }
    let queryable = format!(
        "{} on Interface(lo)+CertCommonName(actor-1)+Transport(Quic)+{} is unauthorized to Declare/Undeclare Queryable (ingress) on {run_keys}/weights",
        actor_cert.session().zid(),
        actor_cert.session().zid()
    );
    assert!(router.log().contains(&queryable), "no denial of actor-1's queryable in the log");
}

#[test]
fn an_actor_in_another_network_namespace_trains_through_the_secure_router() {
    let Some(namespace) = Namespace::create(0) else {
        println!("skipped: creating a network namespace and a veth pair needs root (and `ip`)");
        return;
    };
    let run = Run::new("secure-netns");
    let port = run.endpoint.rsplit(':').next().unwrap().to_string();
    // The router's certificate names the address the other host reaches it at.
    let endpoint = format!("quic/{}:{port}", namespace.host_address);
    let certs = secure_configs(&run.dir.join("certs"), &endpoint, &["remote"]);
    let router = Process::start(
        &run.dir,
        "router",
        "tennis-router",
        &["--config", certs.join("router.json5").to_str().unwrap()],
    );
    router.wait_for_log("routing");
    let args = through_router(run.learner_args(8, &[]), "--listen", &certs.join("learner.json5"));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let mut learner = Process::start(&run.dir, "learner", "tennis-learner", &args);
    let args = through_router(
        run.actor_args("remote", &endpoint),
        "--connect",
        &certs.join("remote.json5"),
    );
    let mut actor = Process::start_with(
        &run.dir,
        "actor-in-namespace",
        namespace.exec(&binary("tennis-actor")).args(&args),
    );
    learner.wait_success();
    actor.wait_success();
    assert!(actor.log().contains("training_over: true"), "{}", actor.log());
    assert_eq!(run.train_log().len(), 8);
}

/// Self-play through the secure router: the learner's league members reach an actor that was
/// there from the start and one that joined after two were published (by query or by the
/// members published since: the test does not tell which), and training runs to its end.
#[test]
fn the_league_reaches_its_actors_through_the_secure_router() {
    let run = Run::new("secure-league");
    let endpoint = run.endpoint.replacen("tcp/", "quic/", 1);
    let certs = secure_configs(&run.dir.join("certs"), &endpoint, &["a1", "a2"]);
    let router = Process::start(
        &run.dir,
        "router",
        "tennis-router",
        &["--config", certs.join("router.json5").to_str().unwrap()],
    );
    router.wait_for_log("routing");
    let league = ["--league", "1", "--league-every", "100", "--league-size", "2"];
    let args = run.learner_args(40, &league);
    let args = through_router(args, "--listen", &certs.join("learner.json5"));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let mut learner = Process::start(&run.dir, "learner", "tennis-learner", &args);
    learner.wait_for_log("serving");
    let actor = |id: &str| {
        let args = through_router(
            run.actor_args(id, &endpoint),
            "--connect",
            &certs.join(format!("{id}.json5")),
        );
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        Process::start(&run.dir, id, "tennis-actor", &args)
    };
    let mut first = actor("a1");
    wait_until("two league members", || {
        (learner.log().matches("league member").count() >= 2).then_some(())
    });
    let mut late = actor("a2");
    learner.wait_success();
    for actor in [&mut first, &mut late] {
        actor.wait_success();
        let joined = field(&actor.log(), "league_members").unwrap();
        assert!(joined >= 2.0, "{} took {joined} league members:\n{}", actor.name, actor.log());
    }
    assert_eq!(run.train_log().len(), 40);
}

/// The host topology made secure (`secure.sh --hosts`): two hosts' routers, each a client of the
/// hub with its host certificate, their actors plain clients on their own loopback ports (as
/// `launch/actors.sh --secure` starts them). Training runs through them; an actor behind host
/// h2's router that takes an id of host h1 is denied at the hub, because a host's certificate
/// lets it put only its own actors' keys, and the learner never hears from it.
#[test]
fn the_secure_hub_lets_each_host_put_only_its_own_actors_keys() {
    const MATCHES: u64 = 40;
    let run = Run::new("secure-hub");
    let endpoint = run.endpoint.replacen("tcp/", "quic/", 1);
    let certs = secure_configs_of(&["--hosts"], &run.dir.join("certs"), &endpoint, &["h1", "h2"]);
    let hub = Process::start_with(
        &run.dir,
        "hub",
        Command::new(binary("tennis-router"))
            .env_remove("RUST_LOG")
            .arg("--config")
            .arg(certs.join("router.json5")),
    );
    hub.wait_for_log("routing");
    let args =
        through_router(run.learner_args(MATCHES, &[]), "--listen", &certs.join("learner.json5"));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let mut learner = Process::start(&run.dir, "learner", "tennis-learner", &args);
    learner.wait_for_log("serving");

    let client = Path::new(env!("CARGO_MANIFEST_DIR")).join("../launch/zenoh/client.json5");
    let mut routers = Vec::new();
    let mut actors = Vec::new();
    for (host, ids) in [("h1", ["h1-1", "h1-2"]), ("h2", ["h2-1", "h1-9"])] {
        let local = free_endpoint();
        let config = certs.join(format!("host-{host}.json5"));
        let config = config.to_str().unwrap();
        let router = Process::start(
            &run.dir,
            &format!("router-{host}"),
            "tennis-router",
            &["--config", config, "--listen", &local],
        );
        router.wait_for_log("routing");
        routers.push(router);
        for id in ids {
            let mut args = run.actor_args(id, &local);
            args.extend(["--config".to_string(), client.to_str().unwrap().to_string()]);
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            actors.push((id, Process::start(&run.dir, id, "tennis-actor", &args)));
        }
    }
    learner.wait_success();
    assert_eq!(match_indices(&run.train_log()), (0..MATCHES).collect::<Vec<u64>>());
    let taken = field(&learner.log(), "transitions").expect("the learner's transitions") as u64;
    let mut acknowledged = 0;
    for (id, actor) in &mut actors {
        actor.wait_success();
        let log = actor.log();
        assert!(log.contains("training_over: true"), "{id} never heard training was over: {log}");
        let acked = reported(&log, "transitions_acknowledged");
        if *id == "h1-9" {
            assert_eq!(acked, 0, "the impostor's transitions were taken: {log}");
            assert!(reported(&log, "batches") > 0, "the impostor never tried: {log}");
        } else {
            assert!(acked > 0, "{id} trained nothing through its host's router: {log}");
        }
        acknowledged += acked;
    }
    assert_eq!(taken, acknowledged, "the learner took exactly what the hosts' own actors sent");
    let denied =
        format!("is unauthorized to Put (ingress) on tennis/{}/transitions/h1-9", run.run_id);
    let log = hub.log();
    let refusals: Vec<&str> = log.lines().filter(|l| l.ends_with(&denied)).collect();
    assert!(
        refusals.iter().any(|l| l.contains("CertCommonName(host-h2)")),
        "the hub did not deny host h2's put as h1-9:\n{log}"
    );
    println!(
        "secure hub: 2 hosts, 3 actors of their own and an impostor; {MATCHES} matches, {taken} \
         transitions taken, all from the hosts' own actors; {} refusals logged for the impostor",
        refusals.len()
    );
}
