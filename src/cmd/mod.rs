//! One module per subcommand.

pub mod apply;
pub mod calibrate;
pub mod export;
pub mod log_options;
pub mod navigate;
pub mod noise;
pub mod noise_plot;
pub mod plot_intervals;
pub mod record;
pub mod reproduce;
pub mod simulate;
pub mod verify;
