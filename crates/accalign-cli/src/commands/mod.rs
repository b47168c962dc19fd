//! One module per subcommand; each has `run(ctx, args)`.

pub mod apply;
pub mod budget;
pub mod calibrate;
pub mod convert;
pub mod gravity;
pub mod inspect;
pub mod replay;
pub mod simulate;

/// What every command may need besides its own arguments.
#[derive(Clone, Debug)]
pub struct Context {
    /// Draw progress bars (still hidden when stderr is not a terminal).
    pub progress: bool,
}
