//! `rolltyre road …` (issue 4).

use clap::Subcommand;

#[derive(Debug, Subcommand)]
pub enum RoadCommand {}

pub fn run(c: RoadCommand) -> Result<(), crate::Error> {
    match c {}
}
