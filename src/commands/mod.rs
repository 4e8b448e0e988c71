//! One module per subcommand.

pub mod bench;
pub mod chain;
pub mod ocr;
pub mod theory;
