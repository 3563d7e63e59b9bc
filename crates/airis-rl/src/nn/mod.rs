//! Network building blocks: the MLP bodies, the off-policy critics, the recurrent
//! cells, and flat parameter vectors for checkpoints.

pub mod activation;
pub mod dense;
pub mod gaussian;
pub mod init;
pub mod limits;
pub mod mlp;
pub mod params;
pub mod recurrent;
pub mod relu_mlp;

pub use dense::{DenseCache, DenseMlp};
pub use gaussian::{LN_2PI, gaussian_entropy, gaussian_log_prob, gaussian_log_prob_scalar};
pub use mlp::Mlp;
pub use recurrent::{GruCell, LstmCell, MogMatrix, MogrifierLstm, Rnn, RnnState};
pub use relu_mlp::ReluMlp;
