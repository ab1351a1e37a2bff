//! Two real Zenoh sessions on 127.0.0.1 built from the common options: a message published with
//! blocking congestion control arrives and validates; multicast scouting is off in every
//! configuration. Bounded by timeouts; nothing leaves the machine.

use std::net::TcpListener;
use std::time::Duration;
use tennis_protocol::*;
use tennis_transport::{open_session, zenoh_config, ZenohArgs};
use zenoh::qos::CongestionControl;

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

#[test]
fn multicast_scouting_is_always_off_and_nothing_listens_unasked() {
    let plain = zenoh_config(&ZenohArgs::default()).unwrap();
    assert_eq!(plain.get_json("scouting/multicast/enabled").unwrap().trim(), "false");
    let listening = plain.get_json("listen/endpoints").unwrap();
    assert!(!listening.contains("tcp"), "listens on {listening} by default");
    let path = std::env::temp_dir().join(format!("tennis-zenoh-{}.json5", std::process::id()));
    std::fs::write(&path, "{ mode: \"peer\", scouting: { multicast: { enabled: true } } }")
        .unwrap();
    let args = ZenohArgs {
        config: Some(path.clone()),
        connect: vec!["tcp/127.0.0.1:7999".into()],
        ..ZenohArgs::default()
    };
    let from_file = zenoh_config(&args).unwrap();
    assert_eq!(from_file.get_json("scouting/multicast/enabled").unwrap().trim(), "false");
    assert!(from_file.get_json("connect/endpoints").unwrap().contains("tcp/127.0.0.1:7999"));
    std::fs::remove_file(&path).unwrap();
    let broken =
        ZenohArgs { config: Some("/nonexistent/zenoh.json5".into()), ..ZenohArgs::default() };
    assert!(zenoh_config(&broken).is_err());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_message_crosses_two_sessions_on_loopback() {
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let listener = open_session(&ZenohArgs::listening(&endpoint)).await.unwrap();
    let connector = open_session(&ZenohArgs::connecting(&endpoint)).await.unwrap();
    let keys = Keys::new("session-test").unwrap();
    let subscriber = listener.declare_subscriber(keys.flow()).await.unwrap();
    let message = Message::Flow(FlowControl {
        header: Header::new("session-test"),
        paused: true,
        received: Default::default(),
        summaries_received: Default::default(),
        window_batches: 4,
    });
    let bytes = encode(&message);
    // Publish until the subscription has propagated (it is asynchronous), at most five seconds.
    let received = tokio::time::timeout(Duration::from_secs(5), async {
        loop {
            connector
                .put(keys.flow(), bytes.clone())
                .congestion_control(CongestionControl::Block)
                .await
                .unwrap();
            if let Ok(Ok(sample)) =
                tokio::time::timeout(Duration::from_millis(100), subscriber.recv_async()).await
            {
                return sample.payload().to_bytes().to_vec();
            }
        }
    })
    .await
    .expect("no message within five seconds");
    assert_eq!(receive(&received, "session-test").unwrap(), message);
    connector.close().await.unwrap();
    listener.close().await.unwrap();
}

#[test]
fn the_example_configurations_parse_and_keep_multicast_off() {
    let directory = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../launch/zenoh");
    let mut seen = 0;
    for entry in std::fs::read_dir(&directory).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "json5") {
            continue; // secure.sh writes the secure topology's (tests/tests/secure.rs uses them)
        }
        let args = ZenohArgs { config: Some(path.clone()), ..ZenohArgs::default() };
        let config = zenoh_config(&args).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(config.get_json("scouting/multicast/enabled").unwrap().trim(), "false");
        seen += 1;
    }
    assert_eq!(seen, 4, "four example configurations");
}
