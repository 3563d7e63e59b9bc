//! Small conversions between `Vec<f32>` and burn tensors.

use burn::tensor::{Device, Tensor, TensorData};

/// Builds a `[rows, cols]` tensor from f32 data.
pub fn tensor2(data: Vec<f32>, rows: usize, cols: usize, device: &Device) -> Tensor<2> {
    Tensor::from_data(TensorData::new(data, [rows, cols]), device)
}

/// Reads a tensor into a `Vec<f32>`, or says why its data are not `f32` (never an
/// empty vector in their place).
pub fn to_vec(t: Tensor<2>) -> Result<Vec<f32>, String> {
    t.into_data().try_to_vec::<f32>().map_err(|e| format!("tensor data are not f32: {e:?}"))
}
