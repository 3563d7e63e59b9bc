//! Network building blocks: the MLP bodies, the off-policy critics, the recurrent
//! cells, and flat parameter vectors for checkpoints.

pub mod activation;
pub mod dense;
pub mod init;
pub mod mlp;
pub mod params;
pub mod recurrent;
pub mod relu_mlp;

pub use dense::{DenseCache, DenseMlp};
pub use mlp::Mlp;
pub use recurrent::{GruCell, LstmCell, MogMatrix, MogrifierLstm, Rnn, RnnState};
pub use relu_mlp::{Critics, ReluMlp};
