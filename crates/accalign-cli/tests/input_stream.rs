//! The input layer: indexed and linear reading give the same time-ordered stream, the linear
//! fallback reorders within its window, and the counters see out-of-order, duplicate and gap
//! events and rejections.
#![allow(clippy::unwrap_used)] // a test may panic on what it does not expect

mod common;

use accalign_cli::input::{
    Access, Input, InputOptions, LinearReason, RoleOverrides, Roles, Scope, StreamItem,
};
use accalign_cli::msg::Role;
use common::*;

fn read_all(
    path: &std::path::Path,
    scope: Scope,
) -> (Input, Vec<StreamItem>, accalign_cli::input::StreamStats) {
    let input = Input::open(path, InputOptions::default()).expect("open");
    let roles = Roles::detect(input.info(), &RoleOverrides::default()).expect("roles");
    let mut stream = input.stream(&roles, scope).expect("stream");
    let items: Vec<StreamItem> = stream.by_ref().map(|i| i.expect("item")).collect();
    let stats = stream.stats().clone();
    (input, items, stats)
}

/// IMU at 100 Hz and a 1 Hz fix, written with log times shuffled locally (±30 ms).
fn shuffled_messages() -> Vec<(usize, u64, Vec<u8>)> {
    let mut msgs = resting_imu(0, 1_000_000_000, 400, 9.81);
    for k in 0..4u64 {
        let t = 1_000_000_000 + k * 1_000_000_000;
        msgs.push((
            1,
            t,
            fix_cdr(t, 45.0, 7.0, 200.0, if k == 2 { -1 } else { 0 }),
        ));
    }
    msgs.sort_by_key(|m| m.1);
    for pair in msgs.chunks_mut(4) {
        pair.reverse(); // file order ≠ log-time order, within 40 ms
    }
    msgs
}

#[test]
fn indexed_and_linear_streams_agree_and_are_time_ordered() {
    let dir = tempfile::tempdir().expect("tempdir");
    let channels = [Channel::imu("/imu"), Channel::fix("/fix")];
    let (a, b) = (
        dir.path().join("indexed.mcap"),
        dir.path().join("linear.mcap"),
    );
    write_mcap(&a, indexed_options(), &channels, &shuffled_messages());
    write_mcap(&b, no_summary_options(), &channels, &shuffled_messages());

    let (input_a, items_a, stats_a) = read_all(&a, Scope::AllChannels);
    let (input_b, items_b, stats_b) = read_all(&b, Scope::AllChannels);
    assert_eq!(input_a.info().access, Access::Indexed);
    assert_eq!(
        input_b.info().access,
        Access::Linear(LinearReason::NoSummary)
    );
    assert_eq!(items_a.len(), 404);
    let times = |items: &[StreamItem]| {
        items
            .iter()
            .map(|i| i.message.log_time_ns)
            .collect::<Vec<_>>()
    };
    assert!(times(&items_a).windows(2).all(|w| w[0] <= w[1]));
    assert_eq!(times(&items_a), times(&items_b));
    assert_eq!(
        stats_b.late_beyond_window, 0,
        "the shuffle is within the 1 s window"
    );
    for stats in [&stats_a, &stats_b] {
        let fix = stats
            .channels
            .values()
            .find(|c| c.messages == 4)
            .expect("fix channel");
        assert_eq!(fix.rejected.get("no_fix"), Some(&1));
        let imu = stats
            .channels
            .values()
            .find(|c| c.messages == 400)
            .expect("imu channel");
        let timing = imu.timing.as_ref().expect("timing");
        assert_eq!(
            (timing.out_of_order, timing.duplicate_stamps, timing.gaps),
            (0, 0, 0)
        );
        assert_eq!(timing.nominal_period_ns, Some(10_000_000));
    }
    // The first IMU sample is in FRD: level and at rest → z ≈ −g.
    let first = items_a
        .iter()
        .find_map(|i| i.decoded.imu.clone())
        .expect("imu")
        .expect("usable");
    assert!((first.specific_force_mps2.z() + 9.81).abs() < 0.02);
}

#[test]
fn stamp_events_are_counted() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("events.mcap");
    let mut stamps: Vec<u64> = (0..100).map(|i| 1_000_000_000 + i * 10_000_000).collect();
    stamps[50] = stamps[49]; // duplicate
    stamps.swap(60, 61); // one out of order
    for s in stamps.iter_mut().skip(80) {
        *s += 500_000_000; // one gap of 0.51 s
    }
    let msgs: Vec<_> = stamps
        .iter()
        .enumerate()
        .map(|(i, &s)| {
            (
                0,
                1_000_000_000 + i as u64 * 10_000_000,
                imu_cdr(s, [0.0, 0.0, 9.81], [0.0; 3]),
            )
        })
        .collect();
    write_mcap(&path, indexed_options(), &[Channel::imu("/imu")], &msgs);
    let (_, items, stats) = read_all(&path, Scope::RoleChannels);
    assert_eq!(items.len(), 100);
    let t = stats
        .channels
        .values()
        .next()
        .and_then(|c| c.timing.clone())
        .expect("timing");
    assert_eq!(
        (t.duplicate_stamps, t.out_of_order, t.gaps),
        (1, 1, 1),
        "{t:?}"
    );
    assert!(t.longest_interval_ns >= 500_000_000);
}

#[test]
fn role_scope_reads_only_role_channels() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("roles.mcap");
    let mut msgs = resting_imu(0, 1_000_000_000, 50, 9.81);
    msgs.extend((0..5).map(|k| (1, 1_000_000_000 + k * 100_000_000, b"{}".to_vec())));
    msgs.sort_by_key(|m| m.1);
    let other = Channel {
        topic: "/diagnostics",
        schema: "x/msg/Other",
        schema_encoding: "ros2msg",
        schema_text: "",
        message_encoding: "cdr",
    };
    write_mcap(
        &path,
        indexed_options(),
        &[Channel::imu("/imu"), other],
        &msgs,
    );
    let (input, items, _) = read_all(&path, Scope::RoleChannels);
    assert_eq!(items.len(), 50);
    let (_, all, _) = read_all(&path, Scope::AllChannels);
    assert_eq!(all.len(), 55);
    assert!(all.iter().filter(|i| i.decoded.is_empty()).count() == 5);
    let roles = Roles::detect(input.info(), &RoleOverrides::default()).expect("roles");
    assert!(roles.get(Role::Position).is_none() && roles.get(Role::Velocity).is_none());
    let unsupported = input
        .info()
        .channels
        .values()
        .find(|c| c.topic == "/diagnostics")
        .expect("channel");
    assert!(unsupported.kind.is_err());
}

#[test]
fn real_jackal_log_reads_indexed_with_frame_typed_samples() {
    let (input, items, stats) = read_all(&jackal(), Scope::RoleChannels);
    assert_eq!(input.info().access, Access::Indexed);
    assert_eq!(items.len(), 6121);
    assert_eq!(stats.total_messages(), 6121);
    let imu = items
        .iter()
        .find_map(|i| i.decoded.imu.clone())
        .expect("imu")
        .expect("usable");
    assert_eq!(imu.frame_id, "base_link");
    assert!(
        imu.specific_force_mps2.z() < -9.7,
        "upright FLU IMU → FRD z ≈ −g"
    );
    let attitude = items
        .iter()
        .find_map(|i| i.decoded.attitude.clone())
        .expect("attitude")
        .expect("usable");
    assert_eq!(attitude.frame_id, "odom");
}
