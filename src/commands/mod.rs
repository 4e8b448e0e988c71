//! One module per subcommand.

pub mod chain;
pub mod theory;
