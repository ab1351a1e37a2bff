//! The wire format end to end: round trips, compactness, every rejection, and decoding of
//! arbitrary or corrupted bytes that never panics (property tests).

use proptest::prelude::*;
use tennis_protocol::*;
use tennis_sim::{
    play_out, Match, MatchConfig, Opponent, Phase, Policy, RandomPolicy, StartFatigue,
    OBSERVATION_SIZE,
};

const RUN: &str = "test-run";

/// A batch of real transitions from random play.
fn real_batch(steps: usize, seed: u64) -> TransitionBatch {
    let mut state = Match::new(MatchConfig::training(0.5), seed).unwrap();
    let mut policy = RandomPolicy::new(seed);
    let mut batch = TransitionBatch::new(RUN, "actor-0", seed, 3, steps);
    for step in 0..steps {
        if state.is_over() {
            // As an actor does: the next match starts.
            state = Match::new(MatchConfig::training(0.5), seed ^ step as u64).unwrap();
        }
        let observation = state.observation();
        let action = policy.select_action(&state);
        let outcome = state.step(action).unwrap();
        batch.push(
            0,
            &observation,
            action,
            outcome.reward as f32,
            &state.observation(),
            &state.action_mask(),
            &outcome,
        );
    }
    batch
}

fn snapshot() -> WeightSnapshot {
    WeightSnapshot {
        header: Header::new(RUN),
        version: 1200,
        matches: 40,
        schedule: PlaySchedule {
            match_config: MatchConfig::training(0.44),
            epsilon: 0.9,
            phase_shares: PhaseShares([0.25, 1.0, 0.5]),
            sparring: Some(Sparring {
                styles: vec![Opponent::Baseliner, Opponent::Adaptive],
                league_share: 0.8,
                league_every: 500,
                league_size: 8,
                league_epsilon: 0.25,
            }),
            start_fatigue: StartFatigue::Uniform,
        },
        training_over: false,
        architecture: "dueling".into(),
        tensors: vec![
            NamedTensor {
                name: "fc1.weight".into(),
                shape: vec![2, 3],
                values: FloatBlock(vec![0.5; 6]),
            },
            NamedTensor {
                name: "fc1.bias".into(),
                shape: vec![2],
                values: FloatBlock(vec![-0.25, 0.125]),
            },
        ],
    }
}

fn every_kind() -> Vec<Message> {
    let mut state = Match::new(MatchConfig::evaluation(0.6), 1).unwrap();
    play_out(&mut state, &mut RandomPolicy::new(1)).unwrap();
    vec![
        Message::Transitions(real_batch(64, 1)),
        Message::Summary(MatchSummary {
            header: Header::new(RUN),
            actor_id: "actor-0".into(),
            sequence: 7,
            finished: FinishedMatch {
                index: 7,
                policy_version: 3,
                skill: 0.6,
                epsilon: 0.5,
                stats: state.into_stats(),
            },
        }),
        Message::Weights(snapshot()),
        Message::Flow(FlowControl {
            header: Header::new(RUN),
            paused: true,
            received: [("actor-0".to_string(), 41)].into(),
            summaries_received: [("actor-0".to_string(), 3)].into(),
            window_batches: 4,
        }),
        Message::LearnerStatus(LearnerStatus {
            header: Header::new(RUN),
            updates: 10,
            transitions_received: 128,
            buffer_len: 128,
            actors_seen: 2,
            transitions_per_second: 5000.0,
            updates_per_second: 900.0,
            rejected: [("foreign_run".to_string(), 2)].into_iter().collect(),
        }),
    ]
}

#[test]
fn every_message_round_trips_and_validates() {
    for message in every_kind() {
        let bytes = encode(&message);
        assert_eq!(receive(&bytes, RUN).unwrap(), message);
    }
}

#[test]
fn float_arrays_travel_as_byte_blocks() {
    let batch = real_batch(256, 2);
    let payload = 256 * (2 * OBSERVATION_SIZE * 4 + 4 + 1 + 2 + 1 + 1 + 1 + 1);
    let encoded = encode(&Message::Transitions(batch.clone())).len();
    // Element by element, MessagePack spends 5 bytes per f32: 25% over the payload.
    assert!(encoded < payload + 300, "{encoded} bytes for a {payload}-byte payload");
    let bits = u16::from_le_bytes([batch.next_masks.0[6], batch.next_masks.0[7]]);
    assert_eq!(batch.next_mask(3), unpack_mask(bits));
}

#[test]
fn masks_pack_into_sixteen_bits() {
    for phase in Phase::ALL {
        assert_eq!(unpack_mask(pack_mask(&phase.mask())), phase.mask());
    }
    assert_eq!(pack_mask(&Phase::Serve.mask()), 0b111);
    assert_eq!(pack_mask(&Phase::Rally.mask()), 0b11_1100_0000);
}

fn rejected(message: &Message) -> Rejection {
    receive(&encode(message), RUN).unwrap_err()
}

#[test]
fn foreign_runs_other_versions_and_garbage_are_rejected() {
    let mut other_run = snapshot();
    other_run.header.run_id = "another-run".into();
    assert_eq!(rejected(&Message::Weights(other_run)).reason(), "foreign_run");
    let mut other_version = snapshot();
    other_version.header.protocol_version = PROTOCOL_VERSION + 1;
    assert_eq!(rejected(&Message::Weights(other_version)).reason(), "version");
    assert_eq!(receive(b"\xc1 not msgpack", RUN).unwrap_err().reason(), "corrupt");
    assert_eq!(receive(&[], RUN).unwrap_err().reason(), "corrupt");
    let garbage = b"\xc1 not msgpack";
    let framed = [&crc32fast::hash(garbage).to_le_bytes()[..], garbage].concat();
    assert_eq!(receive(&framed, RUN).unwrap_err().reason(), "undecodable");
}

/// What a cut link once delivered (docs/reliability.md): bytes that were not the message sent. Two
/// such damages that still decode to a valid message are caught by the checksum.
#[test]
fn damaged_bytes_that_would_still_decode_are_caught_by_the_checksum() {
    let mut batch = real_batch(8, 1);
    batch.rewards.0[3] = 0.123_456;
    let sent = encode(&Message::Transitions(batch));
    let reward = 0.123_456f32.to_le_bytes();
    let at = sent.windows(4).position(|w| w == reward).expect("the reward's bytes");
    let mut changed = sent.clone();
    changed[at..at + 4].copy_from_slice(&0.5f32.to_le_bytes());
    let body: Message = rmp_serde::from_slice(&changed[4..]).expect("the body still decodes");
    assert!(validate(&body, RUN).is_ok(), "and validates: only the checksum can tell");
    assert_eq!(receive(&changed, RUN).unwrap_err().reason(), "corrupt");
    // The head of one message and the tail of another of the same shape.
    let other = encode(&Message::Transitions(real_batch(8, 2)));
    let spliced = [&sent[..sent.len() / 2], &other[other.len() / 2..]].concat();
    assert_eq!(spliced.len(), sent.len());
    assert_eq!(receive(&spliced, RUN).unwrap_err().reason(), "corrupt");
}

#[test]
fn bad_transitions_are_rejected_with_their_reason() {
    type Corruption = Box<dyn Fn(&mut TransitionBatch)>;
    let cases: Vec<(&str, Corruption)> = vec![
        ("non_finite", Box::new(|b| b.rewards.0[5] = f32::NAN)),
        ("non_finite", Box::new(|b| b.next_observations.0[40] = f32::INFINITY)),
        (
            "malformed",
            Box::new(|b| {
                b.rewards.0.pop();
            }),
        ),
        (
            "malformed",
            Box::new(|b| {
                b.observations.0.truncate(17);
            }),
        ),
        ("malformed", Box::new(|b| b.terminated.0[0] = 2)),
        (
            "malformed",
            Box::new(|b| {
                b.next_masks.0[0] = 0;
                b.next_masks.0[1] = 0;
            }),
        ),
        ("malformed", Box::new(|b| b.next_masks.0[1] = 0x80)),
        (
            "malformed",
            Box::new(|b| {
                b.terminated.0[3] = 1;
                b.truncated.0[3] = 1;
            }),
        ),
        (
            "malformed",
            Box::new(|b| {
                b.terminated.0[3] = 1;
                b.point_over.0[3] = 0;
            }),
        ),
        ("malformed", Box::new(|b| b.point_over.0[1] = 3)),
        (
            "malformed",
            Box::new(|b| {
                b.point_over.0.pop();
            }),
        ),
        ("malformed", Box::new(|b| b.actor_id = "a/b".into())),
        ("action", Box::new(|b| b.actions.0[2] = 10)),
        // The first transition is a serve: a rally shot is invalid in its phase.
        ("action", Box::new(|b| b.actions.0[0] = 7)),
    ];
    for (reason, corrupt) in cases {
        let mut batch = real_batch(32, 4);
        corrupt(&mut batch);
        let rejection = rejected(&Message::Transitions(batch));
        assert_eq!(rejection.reason(), reason, "{rejection}");
    }
}

#[test]
fn bad_snapshots_are_rejected() {
    let mut wrong_shape = snapshot();
    wrong_shape.tensors[0].shape = vec![3, 3];
    assert_eq!(rejected(&Message::Weights(wrong_shape)).reason(), "malformed");
    let mut nan = snapshot();
    nan.tensors[1].values.0[0] = f32::NAN;
    assert_eq!(rejected(&Message::Weights(nan)).reason(), "non_finite");
    let mut twice = snapshot();
    twice.tensors[1].name = "fc1.weight".into();
    twice.tensors[1].shape = vec![2, 3];
    twice.tensors[1].values = FloatBlock(vec![0.0; 6]);
    assert_eq!(rejected(&Message::Weights(twice)).reason(), "malformed");
    let mut skill = snapshot();
    skill.schedule.match_config.skill = 1.5;
    assert_eq!(rejected(&Message::Weights(skill)).reason(), "malformed");
    let mut drawn_without_fatigue = snapshot();
    drawn_without_fatigue.schedule.match_config.fatigue = false;
    let rejection = rejected(&Message::Weights(drawn_without_fatigue.clone()));
    assert!(rejection.to_string().contains("fatigues drawn at the start"), "{rejection}");
    drawn_without_fatigue.schedule.start_fatigue = StartFatigue::Fresh;
    assert!(validate(&Message::Weights(drawn_without_fatigue), RUN).is_ok());
    let spar = |edit: fn(&mut Sparring)| {
        let mut s = snapshot();
        edit(s.schedule.sparring.as_mut().unwrap());
        rejected(&Message::Weights(s)).to_string()
    };
    assert!(spar(|s| s.styles.push(Opponent::Paper)).contains("not a playing style"));
    assert!(spar(|s| s.styles.push(Opponent::External)).contains("not a playing style"));
    assert!(spar(|s| s.league_share = 1.5).contains("league share"));
    assert!(spar(|s| s.league_share = f64::NAN).contains("league share"));
    assert!(spar(|s| s.league_epsilon = -0.1).contains("league epsilon"));
    assert!(spar(|s| s.league_epsilon = f64::NAN).contains("league epsilon"));
    assert!(spar(|s| s.styles.clear()).contains("need styles"));
    assert!(spar(|s| s.league_size = MAX_LEAGUE + 1).contains("kept"));
    assert!(spar(|s| s.league_every = 0).contains("kept"));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let _ = receive(&bytes, RUN);
    }

    #[test]
    fn corrupted_messages_never_panic(kind in 0usize..5, flips in proptest::collection::vec((any::<usize>(), any::<u8>()), 1..8), cut in any::<usize>()) {
        let mut bytes = encode(&every_kind()[kind]);
        for (at, value) in flips {
            let at = at % bytes.len();
            bytes[at] ^= value;
        }
        let _ = receive(&bytes, RUN);
        bytes.truncate(cut % (bytes.len() + 1));
        let _ = receive(&bytes, RUN);
    }

    #[test]
    fn random_transition_batches_round_trip(steps in 1usize..200, seed in any::<u64>()) {
        let message = Message::Transitions(real_batch(steps, seed));
        prop_assert_eq!(receive(&encode(&message), RUN).unwrap(), message);
    }
}

#[test]
fn flow_control_holds_an_actor_beyond_its_window_or_when_paused() {
    let flow = FlowControl {
        header: Header::new(RUN),
        paused: false,
        received: [("a".to_string(), 9)].into(),
        summaries_received: Default::default(),
        window_batches: 4,
    };
    // Batches 0..=9 of actor a were taken in: it may publish 10, 11, 12 and 13.
    assert!(!flow.holds("a", 10, 0));
    assert!(!flow.holds("a", 13, 0));
    assert!(flow.holds("a", 14, 0));
    // An actor the learner has not heard from yet may publish its first four.
    assert!(!flow.holds("b", 3, 0));
    assert!(flow.holds("b", 4, 0));
    // After the learner restarted, an actor it does not know yet may publish four beyond the
    // batch it had reached when the learner's signals stopped listing it.
    assert!(!flow.holds("b", 31, 28));
    assert!(flow.holds("b", 32, 28));
    assert!(FlowControl { paused: true, ..flow }.holds("a", 10, 0));
}

#[test]
fn each_message_of_a_stream_is_taken_once_and_in_order() {
    // The first message heard from an actor starts its stream, wherever it is.
    assert_eq!(Admission::of(None, 0), Admission::Take);
    assert_eq!(Admission::of(None, 57), Admission::Take);
    assert_eq!(Admission::of(Some(9), 10), Admission::Take);
    // Sent again after it was taken: dropped.
    assert_eq!(Admission::of(Some(9), 9), Admission::Duplicate);
    assert_eq!(Admission::of(Some(9), 0), Admission::Duplicate);
    // Overtook a lost one: not taken until the lost one has been sent again.
    assert_eq!(Admission::of(Some(9), 11), Admission::Early);
}

#[test]
fn phase_shares_are_read_by_phase_name_and_printed_back() {
    let shares: PhaseShares = "serve=0.25, rally=0.5".parse().unwrap();
    assert_eq!(shares.of(Phase::Serve), 0.25);
    assert_eq!(shares.of(Phase::Return), 1.0, "an unnamed phase keeps 1");
    assert_eq!(shares.of(Phase::Rally), 0.5);
    assert_eq!(shares.to_string(), "serve=0.25,rally=0.5");
    assert_eq!(shares.to_string().parse::<PhaseShares>(), Ok(shares));
    assert!("all".parse::<PhaseShares>().unwrap().is_all());
    for (bad, says) in [
        ("volley=0.5", "no phase is called 'volley'"),
        ("rally", "not PHASE=SHARE"),
        ("rally=half", "not a number"),
        ("rally=0", "not in (0, 1]"),
        ("rally=1.5", "not in (0, 1]"),
        ("rally=NaN", "not in (0, 1]"),
    ] {
        let error = bad.parse::<PhaseShares>().unwrap_err();
        assert!(error.contains(says), "{bad}: {error}");
    }
}
