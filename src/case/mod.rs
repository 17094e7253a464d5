//! Case description: the TOML schema, loading with `--set` overrides, validation, presets and
//! the particle builder.

mod builder;
mod key_line;
mod load;
pub mod presets;
mod schema;
mod validate;

#[cfg(test)]
pub(crate) use builder::for_each_point;
pub(crate) use builder::swept_ends;
pub use builder::{Built, build};
pub use key_line::key_line;
pub use load::{apply_set, load_file, load_preset, load_spec, resolve};
pub use presets::{PRESETS, preset};
pub use schema::*;
pub use validate::validate;
