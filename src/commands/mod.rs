//! One module per subcommand.

pub mod bench;
pub mod chain;
pub mod theory;
