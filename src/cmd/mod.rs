//! One module per subcommand.

pub mod apply;
pub mod calibrate;
pub mod simulate;
pub mod verify;
