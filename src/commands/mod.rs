//! One module per subcommand, each a short `run` over named steps (the
//! layout of ripgrep's and cargo's command folders). `main` parses the
//! command line and calls exactly one `run`.
//!
//! Commands may use [`crate::output`], [`headless`] and [`view`]; they never use each
//! other, and none of them uses the desktop app.

pub mod experiment;
pub mod family;
pub mod headless;
pub mod identify;
pub mod record;
pub mod render;
pub mod soak;
pub mod stability;
pub mod stability_axes;
pub mod view;
