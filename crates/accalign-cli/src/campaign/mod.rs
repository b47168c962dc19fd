//! Many logs in one run (theory §14, conventions §5.9): the [`plan`](mod@plan) of logs and outputs, the
//! replays on several threads ([`run`]), one [`record`] per log, and the [`table`] with the
//! fusion of each installation's logs. The Python package runs the same records as Dask tasks
//! and tabulates them with the same function.

pub mod plan;
pub mod record;
pub mod run;
pub mod table;

pub use plan::{Planned, find_logs, plan};
pub use record::{LogEstimate, LogRecord};
pub use table::{Campaign, FuseOptions, GroupBy, tabulate};
