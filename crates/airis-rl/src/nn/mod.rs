//! Network building blocks: the MLP bodies, the off-policy critics, the recurrent
//! cells, and flat parameter vectors for checkpoints.

#[cfg(feature = "burn")]
pub mod activation;
pub mod categorical;
pub mod dense;
pub mod gaussian;
pub mod init;
pub mod limits;
#[cfg(feature = "burn")]
pub mod mlp;
#[cfg(feature = "burn")]
pub mod params;
#[cfg(feature = "burn")]
pub mod recurrent;
#[cfg(feature = "burn")]
pub mod relu_mlp;

pub use dense::{DenseCache, DenseMlp};
pub use gaussian::{LN_2PI, gaussian_log_prob_scalar};
#[cfg(feature = "burn")]
pub use gaussian::{gaussian_entropy, gaussian_log_prob};
#[cfg(feature = "burn")]
pub use mlp::Mlp;
#[cfg(feature = "burn")]
pub use recurrent::{GruCell, LstmCell, MogMatrix, MogrifierLstm, Rnn, RnnState};
#[cfg(feature = "burn")]
pub use relu_mlp::ReluMlp;
