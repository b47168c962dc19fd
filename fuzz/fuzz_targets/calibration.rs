#![no_main]
//! `accalign_cli::fuzzing::Target::Calibration` under libFuzzer: any outcome but a panic is fine.

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = accalign_cli::fuzzing::Target::Calibration.run(data);
});
