//! The fuzz targets of `accalign_cli::fuzzing` on stable Rust: proptest feeds each entry point
//! mutated seeds (bytes set, cut, inserted, removed) and plain random bytes. A panic fails the
//! test; a rejected input must carry the exit class of malformed data (65) or, for a log, of a
//! missing channel (3). `fuzz/` runs the same entry points under libFuzzer.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

use accalign_cli::fuzzing::{Target, decode_message, replay_bytes};
use accalign_cli::input::tf::TransformTree;
use accalign_cli::msg::kind::MessageKind;
use accalign_cli::msg::ros::{
    Header, Quaternion, RosMessage, TfMessage, Transform, TransformStamped,
};
use proptest::prelude::*;

/// One edit of a seed; positions are fractions of its length.
#[derive(Clone, Debug)]
enum Edit {
    Set(f64, u8),
    Cut(f64),
    Insert(f64, Vec<u8>),
    Remove(f64, usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    let at = 0.0..1.0f64;
    prop_oneof![
        4 => (at.clone(), any::<u8>()).prop_map(|(a, b)| Edit::Set(a, b)),
        1 => at.clone().prop_map(Edit::Cut),
        1 => (at.clone(), prop::collection::vec(any::<u8>(), 1..16))
            .prop_map(|(a, b)| Edit::Insert(a, b)),
        1 => (at, 1..64usize).prop_map(|(a, n)| Edit::Remove(a, n)),
    ]
}

fn apply(seed: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut data = seed.to_vec();
    for e in edits {
        let at = |f: f64, len: usize| ((f * len as f64) as usize).min(len);
        match e {
            Edit::Set(f, b) if !data.is_empty() => {
                let i = at(*f, data.len() - 1);
                data[i] = *b;
            }
            Edit::Set(..) => {}
            Edit::Cut(f) => data.truncate(at(*f, data.len())),
            Edit::Insert(f, bytes) => {
                let i = at(*f, data.len());
                data.splice(i..i, bytes.iter().copied());
            }
            Edit::Remove(f, n) => {
                let i = at(*f, data.len());
                data.drain(i..(i + n).min(data.len()));
            }
        }
    }
    data
}

/// A seed of `target` with up to `max_edits` edits, or (one case in eight) random bytes.
fn input(target: Target, max_edits: usize) -> impl Strategy<Value = Vec<u8>> {
    let seeds = target.seeds();
    let n = seeds.len();
    let mutated = (0..n, prop::collection::vec(edit(), 1..=max_edits))
        .prop_map(move |(i, edits)| apply(&seeds[i], &edits));
    prop_oneof![
        7 => mutated,
        1 => prop::collection::vec(any::<u8>(), 0..2048),
    ]
}

fn check(target: Target, data: &[u8], allowed: &[u8]) -> Result<(), TestCaseError> {
    if let Err(e) = target.run(data) {
        prop_assert!(
            allowed.contains(&e.exit_code()),
            "{target:?}: exit {} for a malformed input: {e}",
            e.exit_code()
        );
        prop_assert!(!e.message().contains('\n'), "one line: {e}");
    }
    Ok(())
}

#[test]
fn seeds_are_valid_inputs() {
    let cdr = Target::Cdr.seeds();
    let ros: Vec<MessageKind> = MessageKind::ALL
        .into_iter()
        .filter(|k| k.is_ros())
        .collect();
    // One seed per ROS message kind, then a transform tree.
    assert_eq!(cdr.len(), ros.len() + 1);
    assert_eq!(accalign_cli::fuzzing::tf_message(cdr.last().unwrap()), 9);
    for (kind, seed) in ros.iter().zip(&cdr) {
        decode_message(*kind, seed).unwrap_or_else(|e| panic!("{kind:?}: {e}"));
    }
    let json = Target::Json.seeds();
    let json_kinds = MessageKind::ALL.into_iter().filter(|k| !k.is_ros());
    for (kind, seed) in json_kinds.zip(&json) {
        decode_message(kind, seed).unwrap_or_else(|e| panic!("{kind:?}: {e}"));
    }
    // The last JSON seed is an accalign.Imu with increments instead of rates.
    let increments = json.last().unwrap();
    decode_message(MessageKind::JsonImu, increments).unwrap_or_else(|e| panic!("increments: {e}"));
    assert_eq!(
        accalign_cli::fuzzing::psins(&Target::Psins.seeds()[0]),
        Ok(3)
    );
    assert_eq!(
        accalign_cli::fuzzing::psins_avp(&Target::Psins.seeds()[1]),
        Ok(3)
    );
    assert_eq!(accalign_cli::fuzzing::csv(&Target::Csv.seeds()[0]), Ok(3));
    accalign_cli::fuzzing::calibration_file(&Target::Calibration.seeds()[0])
        .unwrap_or_else(|e| panic!("{e}"));
    accalign_cli::fuzzing::scenario(&Target::Scenario.seeds()[0]).unwrap_or_else(|e| panic!("{e}"));
    for seed in Target::Replay.seeds() {
        let summary = replay_bytes(&seed).unwrap_or_else(|e| panic!("{e}"));
        assert!(summary.counts.imu_compensated > 40, "{:?}", summary.counts);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn cdr_decoders_never_panic(data in input(Target::Cdr, 6)) {
        check(Target::Cdr, &data, &[])?;
    }

    #[test]
    fn json_decoders_never_panic(data in input(Target::Json, 6)) {
        check(Target::Json, &data, &[])?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn psins_reader_rejects_with_65(data in input(Target::Psins, 6)) {
        check(Target::Psins, &data, &[65])?;
    }

    #[test]
    fn csv_reader_rejects_with_65(data in input(Target::Csv, 6)) {
        check(Target::Csv, &data, &[65])?;
    }

    #[test]
    fn calibration_file_rejects_with_65(data in input(Target::Calibration, 6)) {
        check(Target::Calibration, &data, &[65])?;
    }

    #[test]
    fn scenario_file_rejects_with_65(data in input(Target::Scenario, 6)) {
        check(Target::Scenario, &data, &[65])?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn replay_rejects_with_3_or_65(data in input(Target::Replay, 4)) {
        check(Target::Replay, &data, &[3, 65])?;
    }
}

/// A transform of a tree over a few frame names (loops, self-references and missing frames
/// come by themselves), its quaternion anything from unit to NaN.
fn transform() -> impl Strategy<Value = TransformStamped> {
    let name = prop::sample::select(vec!["", "/a", "a", "b", "c", "base_link", "imu_link"]);
    let component = prop_oneof![
        -1.0..1.0f64,
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(1e300)
    ];
    (
        name.clone(),
        name,
        [
            component.clone(),
            component.clone(),
            component.clone(),
            component,
        ],
    )
        .prop_map(|(parent, child, [x, y, z, w])| TransformStamped {
            header: Header {
                frame_id: parent.to_owned(),
                ..Header::default()
            },
            child_frame_id: child.to_owned(),
            transform: Transform {
                rotation: Quaternion { x, y, z, w },
                ..Transform::default()
            },
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn transform_trees_never_panic_and_give_rotations(transforms in prop::collection::vec(transform(), 0..40)) {
        let msg = TfMessage { transforms };
        let data = msg.encode().unwrap();
        accalign_cli::fuzzing::tf_message(&data);
        let mut tree = TransformTree::default();
        tree.add(&msg, true);
        for a in ["a", "b", "c", "base_link", "imu_link"] {
            for b in ["a", "b", "c", "base_link", "imu_link"] {
                if let Some((c, chain)) = tree.rotation(a, b) {
                    prop_assert!((c.transpose() * c - nalgebra::Matrix3::identity()).abs().max() < 1e-9);
                    prop_assert!(chain.len() <= 130);
                }
            }
        }
    }
}
