//! The limits every network's config shares: how wide and how deep.

use crate::error::{RlError, cfg_err};

/// The widest hidden layer (and recurrent state) a config may ask for.
pub const MAX_WIDTH: usize = 65_536;
/// The most hidden layers.
pub const MAX_LAYERS: usize = 16;

/// Checks a list of hidden widths: 1 to [`MAX_LAYERS`] layers of 1 to [`MAX_WIDTH`].
pub fn check_hidden(hidden: &[usize]) -> Result<(), RlError> {
    if hidden.is_empty() || hidden.len() > MAX_LAYERS || hidden.iter().any(|w| *w == 0 || *w > MAX_WIDTH) {
        return Err(cfg_err(
            "hidden",
            format!("{hidden:?}"),
            format!("1 to {MAX_LAYERS} layers, each of width 1 to {MAX_WIDTH}"),
        ));
    }
    Ok(())
}
