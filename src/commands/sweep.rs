//! `roughbed sweep` (not implemented yet: being built under its issue).

use super::{CaseArgs, InputError, Verbosity};

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub case: CaseArgs,
}

pub fn run(_args: Args, _v: Verbosity) -> anyhow::Result<()> {
    Err(InputError("`roughbed sweep` is not implemented yet".into()).into())
}
