//! Network building blocks: the MLP body and the recurrent cells.

pub mod activation;
pub mod init;
pub mod mlp;
pub mod recurrent;

pub use mlp::Mlp;
pub use recurrent::{GruCell, LstmCell, MogMatrix, MogrifierLstm, Rnn, RnnState};
