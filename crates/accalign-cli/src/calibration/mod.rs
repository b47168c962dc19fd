//! Calibration of a triad from a static session (`accalign calibrate`) and the calibration
//! file (`accalign apply`).
//!
//! | module | content |
//! | --- | --- |
//! | [`session`] | one pass over an MCAP, PSINS or CSV input through the static detector |
//! | [`poses`] | static intervals grouped into poses by direction |
//! | [`leveling`] | apparent vertical, tilt, roll, pitch and `|f| − γ` of each pose (theory §3) |
//! | [`two_position`] | per-axis a0, a1 and sigma wherever an axis was up and down (theory §2) |
//! | [`file`](mod@file) | the calibration JSON (`accalign.Calibration`) |
//! | [`report`] | the command's report, text and JSON |
//!
//! The multi-position fit itself is the core's
//! [`accalign_core::calibration_multi::calibrate_multi_position`].

pub mod file;
pub mod leveling;
pub mod poses;
pub mod report;
pub mod session;
pub mod two_position;
